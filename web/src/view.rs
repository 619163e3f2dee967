//! The mapping between world units and canvas pixels: the area fitted into the canvas with a
//! margin, the y axis pointing up as in the paper's figures.

use uav_core::geometry::{Rect, Vec2};

/// World ↔ canvas (device pixels).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// Device pixels per world unit.
    pub scale: f64,
    /// Canvas pixel of the area's (min.x, max.y) corner.
    pub origin: Vec2,
    /// The area shown.
    pub area: Rect,
}

impl View {
    /// Fits `area` into a `width × height` canvas, keeping `margin` pixels free on each side.
    pub fn fit(area: Rect, width: f64, height: f64, margin: f64) -> Self {
        let size = area.size();
        let scale = ((width - 2.0 * margin) / size.x)
            .min((height - 2.0 * margin) / size.y)
            .max(1e-6);
        let used = size * scale;
        let origin = Vec2::new((width - used.x) / 2.0, (height - used.y) / 2.0);
        Self {
            scale,
            origin,
            area,
        }
    }

    /// Canvas pixel of world point `p`.
    pub fn to_canvas(&self, p: Vec2) -> Vec2 {
        Vec2::new(
            self.origin.x + (p.x - self.area.min.x) * self.scale,
            self.origin.y + (self.area.max.y - p.y) * self.scale,
        )
    }

    /// World point of canvas pixel `c`.
    pub fn to_world(&self, c: Vec2) -> Vec2 {
        Vec2::new(
            self.area.min.x + (c.x - self.origin.x) / self.scale,
            self.area.max.y - (c.y - self.origin.y) / self.scale,
        )
    }

    /// A length in world units as pixels.
    pub fn px(&self, world_len: f64) -> f64 {
        world_len * self.scale
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_and_round_trip() {
        let area = Rect::new(Vec2::ZERO, Vec2::splat(100.0));
        let v = View::fit(area, 800.0, 600.0, 20.0);
        assert!((v.scale - 5.6).abs() < 1e-12);
        // The area's top-left corner (0, 100) sits at the left of the centred square.
        assert_eq!(v.to_canvas(Vec2::new(0.0, 100.0)), Vec2::new(120.0, 20.0));
        assert_eq!(v.to_canvas(Vec2::new(100.0, 0.0)), Vec2::new(680.0, 580.0));
        let p = Vec2::new(12.5, 77.0);
        assert!((v.to_world(v.to_canvas(p)) - p).length() < 1e-9);
    }
}
