//! What the layout test sees of a struct shared with the shader (`layout.rs`): its fields'
//! names, offsets, sizes and types, taken from the compiler by `mirrored!`.

/// One field of a mirrored struct, as the layout test compares it with the shader's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Field {
    pub name: &'static str,
    pub offset: usize,
    pub size: usize,
    /// The Rust type, e.g. `u32`, `[u32; 12]`, `sifrc::layout::PlantState`.
    pub ty: &'static str,
}

/// A struct the shader binds, as the layout test sees it.
#[derive(Clone, Copy, Debug)]
pub struct Mirrored {
    pub name: &'static str,
    pub size: usize,
    pub fields: fn() -> Vec<Field>,
}

/// Declares a struct shared with the shader: `#[repr(C)]`, plain old data, and its entry for
/// the layout test (names, offsets and sizes taken from the compiler, not written by hand).
macro_rules! mirrored {
    ($(#[$meta:meta])* pub struct $name:ident { $($(#[$fmeta:meta])* pub $field:ident: $ty:ty,)* }) => {
        $(#[$meta])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
        pub struct $name { $($(#[$fmeta])* pub $field: $ty,)* }

        /// All zeros (std derives `Default` only for arrays of up to 32).
        impl Default for $name {
            fn default() -> Self {
                bytemuck::Zeroable::zeroed()
            }
        }

        impl $name {
            pub const MIRRORED: $crate::engine::mirrored::Mirrored = $crate::engine::mirrored::Mirrored {
                name: stringify!($name),
                size: std::mem::size_of::<$name>(),
                fields: || vec![$($crate::engine::mirrored::Field {
                    name: stringify!($field),
                    offset: std::mem::offset_of!($name, $field),
                    size: std::mem::size_of::<$ty>(),
                    ty: std::any::type_name::<$ty>(),
                },)*],
            };
        }
    };
}

pub(crate) use mirrored;
