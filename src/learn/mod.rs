//! Learned floor classifiers: the model file (a versioned, validated tree
//! ensemble on integer features), the bottom-relative features and their
//! exact threshold transform, the per-pixel samples a trainer reads, and
//! the trainers (histogram gradient boosting; the thesis's REP tree).
//! Pure computation on arrays: the engine side (the recipe, the kernels)
//! is `methods::learned`, the dataset side (sampling frames, `train`) is
//! `training`. docs/SPEC.md, "Learned classifiers".

pub mod boost;
pub mod cnn;
pub mod load;
pub mod model;
pub mod relative;
pub mod rep_tree;
pub mod samples;
