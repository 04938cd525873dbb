//! Training, as opposed to evaluation: the data the classifiers learn
//! from, taken from labelled datasets through a session (the one dataset
//! walk, `session::walk`), so they learn from exactly what the engine
//! computes.
//!
//! - `sampling`: labelled pixels with the engine's feature vector, per
//!   dataset in turn (`groundseg train`);
//! - `trees`: the tree trainers' run on those samples, the model file,
//!   its figures, the samples as CSV for the peers;
//! - `cnn_data`: the `cnn` method's input grids and labels for
//!   tools/train_cnn.py (`groundseg cnn-data`).

pub mod cnn_data;
pub mod sampling;
pub mod trees;
