//! How things look: one colour per robot ([`PALETTE`], by scenario order), the colours of
//! everything else, and the conversion of domain points to the viewer's `f32` pairs.

use coati_model::Vec2;
use rerun::Color;

/// One colour per robot, by scenario order (repeating after the twelfth): its disk, start,
/// goal, paths and clearance lines. None is red, which marks contacts.
pub const PALETTE: [[u8; 3]; 12] = [
    [78, 121, 167],
    [242, 142, 43],
    [89, 161, 79],
    [118, 183, 178],
    [237, 201, 72],
    [176, 122, 161],
    [255, 157, 167],
    [156, 117, 95],
    [140, 210, 255],
    [180, 230, 100],
    [255, 120, 220],
    [160, 140, 255],
];
/// Contact markers and the `d_safe` line.
pub(crate) const CONTACT: [u8; 3] = [255, 40, 40];
pub(crate) const STATIC_GREY: [u8; 3] = [175, 175, 175];
pub(crate) const BOUNDS_GREY: [u8; 3] = [110, 110, 110];
pub(crate) const DYNAMIC_GREY: [u8; 4] = [220, 220, 235, 120];
/// A differential robot's heading line, drawn over its disk.
pub(crate) const HEADING: [u8; 3] = [25, 25, 25];

/// The lines of a comparison's smallest clearances, by kind (robots, static, dynamic).
const KIND_COLORS: [[u8; 3]; 3] = [[100, 160, 255], [255, 150, 40], [120, 210, 90]];

/// The colour of the smallest clearance to things of `kind`, with opacity `alpha`.
pub(crate) fn kind_color(kind: coati_model::Kind, alpha: u8) -> Color {
    let [r, g, b] = match kind {
        coati_model::Kind::Robot => KIND_COLORS[0],
        coati_model::Kind::Static => KIND_COLORS[1],
        _ => KIND_COLORS[2],
    };
    Color::from_unmultiplied_rgba(r, g, b, alpha)
}

/// The colour of the robot at index `i` in the scenario.
pub fn robot_color(i: usize) -> Color {
    robot_color_alpha(i, 255)
}

/// The colour of the robot at index `i`, with opacity `alpha`.
pub(crate) fn robot_color_alpha(i: usize, alpha: u8) -> Color {
    let [r, g, b] = PALETTE[i % PALETTE.len()];
    Color::from_unmultiplied_rgba(r, g, b, alpha)
}

pub(crate) fn rgb([r, g, b]: [u8; 3]) -> Color {
    Color::from_rgb(r, g, b)
}

/// A point as the viewer takes it.
pub(crate) fn xy(p: Vec2) -> [f32; 2] {
    [p.x as f32, p.y as f32]
}
