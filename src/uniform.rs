//! Kernel uniforms. Every kernel's `Params` is a struct of u32 fields, which
//! Rust (`repr(C)`) and WGSL both lay out at byte 4·i for field i, so one
//! field list serves the shader and its CPU twin. `uniform!` declares the
//! Rust side and records the field names; a test reads each shader's
//! `Params` through naga and checks names, offsets and size against it.
//! Fields named `_pN` are padding to the 16-byte multiple WGSL requires.

/// A kernel's uniform: plain u32 fields, at most 16 (one 64-byte slot).
pub trait Uniform: bytemuck::Pod + Default {
    /// The field names in order, as the shader's `Params` names them.
    const FIELDS: &'static [&'static str];
}

/// Declares a uniform struct of u32 fields and its field list.
macro_rules! uniform {
    ($(#[$m:meta])* pub struct $name:ident { $($(#[$fm:meta])* $field:ident),+ $(,)? }) => {
        $(#[$m])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
        #[allow(missing_docs)]
        pub struct $name {
            $($(#[$fm])* pub $field: u32,)+
        }

        impl $crate::uniform::Uniform for $name {
            const FIELDS: &'static [&'static str] = &[$(stringify!($field)),+];
        }
    };
}
pub(crate) use uniform;
