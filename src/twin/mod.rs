//! The scalar CPU reference: one twin per WGSL kernel, in the shader's
//! shape (same loops, same indices, same integer types), each with its
//! uniform `Params`. This is the executable form of docs/SPEC.md. A leaf:
//! the twins know only `common` and the uniform macro, nothing of plans,
//! backends or wgpu (`kernels` lists them, `backend::scalar` runs them).

pub mod box_columns;
pub mod box_rows;
pub mod cnn_expand;
pub mod cnn_input;
pub mod colour;
pub mod colour_outliers;
pub mod common;
pub mod conv;
pub mod gather_planes;
pub mod hist_columns;
pub mod hist_distance;
pub mod hist_rows;
pub mod laws_combine;
pub mod laws_filter;
pub mod laws_outliers;
pub mod mask;
pub mod outlier_count;
pub mod sobel;
pub mod tree_score;
pub mod ulrich_blur;
pub mod ulrich_classify;
pub mod window_stats;
