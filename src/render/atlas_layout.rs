//! The atlas texture's layout that the text and the flat shapes share: its
//! size, and the solid white block in its top-left corner that every flat
//! shape samples (so shapes and glyphs draw in one pass with one texture).

/// Side of the square atlas texture, px.
pub const ATLAS_SIDE: u32 = 1024;
/// Side of the solid white block in the atlas's top-left corner, px: flat
/// shapes sample its middle ([`SOLID_UV`]).
pub const SOLID_BLOCK: u32 = 4;

/// Where flat shapes sample the atlas: the middle of the solid block.
pub const SOLID_UV: [f32; 2] = {
    let c = (SOLID_BLOCK / 2) as f32 / ATLAS_SIDE as f32;
    [c, c]
};
