//! The linear programs of RVO2 (van den Berg et al.): find the velocity closest to the
//! preferred one inside the max-speed disc and on the permitted side of every ORCA line, and,
//! when that is infeasible, the velocity that violates the agent lines least (3-D program).

use crate::geometry::{Vec2, det};

/// RVO2's epsilon for parallel lines.
pub const RVO_EPSILON: f64 = 0.00001;

/// A directed line; the permitted half-plane lies to its left.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    /// A point on the line.
    pub point: Vec2,
    /// Unit direction of the line.
    pub direction: Vec2,
}

/// Solves the 1-D program on line `line_no` subject to lines `0..line_no` and the disc of
/// `radius`. Returns false when infeasible (and leaves `result` untouched).
fn linear_program1(
    lines: &[Line],
    line_no: usize,
    radius: f64,
    opt_velocity: Vec2,
    direction_opt: bool,
    result: &mut Vec2,
) -> bool {
    let line = lines[line_no];
    let dot_product = line.point.dot(line.direction);
    let discriminant = dot_product * dot_product + radius * radius - line.point.length_squared();
    if discriminant < 0.0 {
        // The max-speed circle fully invalidates line `line_no`.
        return false;
    }
    let sqrt_discriminant = discriminant.sqrt();
    let mut t_left = -dot_product - sqrt_discriminant;
    let mut t_right = -dot_product + sqrt_discriminant;

    for other in &lines[..line_no] {
        let denominator = det(line.direction, other.direction);
        let numerator = det(other.direction, line.point - other.point);
        if denominator.abs() <= RVO_EPSILON {
            // Lines are (almost) parallel.
            if numerator < 0.0 {
                return false;
            }
            continue;
        }
        let t = numerator / denominator;
        if denominator >= 0.0 {
            // Line `other` bounds line `line_no` on the right.
            t_right = t_right.min(t);
        } else {
            // Line `other` bounds line `line_no` on the left.
            t_left = t_left.max(t);
        }
        if t_left > t_right {
            return false;
        }
    }

    if direction_opt {
        // Optimise direction.
        *result = if opt_velocity.dot(line.direction) > 0.0 {
            line.point + t_right * line.direction
        } else {
            line.point + t_left * line.direction
        };
    } else {
        // Optimise closest point.
        let t = line.direction.dot(opt_velocity - line.point);
        *result = if t < t_left {
            line.point + t_left * line.direction
        } else if t > t_right {
            line.point + t_right * line.direction
        } else {
            line.point + t * line.direction
        };
    }
    true
}

/// Solves the 2-D program. Returns the number of lines satisfied in order: `lines.len()` on
/// success, otherwise the index of the first line that failed (with `result` the optimum of
/// the lines before it).
pub fn linear_program2(
    lines: &[Line],
    radius: f64,
    opt_velocity: Vec2,
    direction_opt: bool,
    result: &mut Vec2,
) -> usize {
    *result = if direction_opt {
        // Optimise direction; the optimisation velocity is of unit length in this case.
        opt_velocity * radius
    } else if opt_velocity.length_squared() > radius * radius {
        // Optimise closest point and outside circle.
        opt_velocity.normalize() * radius
    } else {
        // Optimise closest point and inside circle.
        opt_velocity
    };

    for i in 0..lines.len() {
        if det(lines[i].direction, lines[i].point - *result) > 0.0 {
            // `result` does not satisfy constraint i: compute a new optimum.
            let temp = *result;
            if !linear_program1(lines, i, radius, opt_velocity, direction_opt, result) {
                *result = temp;
                return i;
            }
        }
    }
    lines.len()
}

/// Solves the 3-D program used when the 2-D one is infeasible: minimises the largest
/// violation of the agent lines (`lines[num_obst_lines..]`) while obstacle lines stay hard.
pub fn linear_program3(
    lines: &[Line],
    num_obst_lines: usize,
    begin_line: usize,
    radius: f64,
    result: &mut Vec2,
    proj_lines: &mut Vec<Line>,
) {
    let mut distance = 0.0;
    for i in begin_line..lines.len() {
        if det(lines[i].direction, lines[i].point - *result) > distance {
            // `result` does not satisfy the constraint of line i.
            proj_lines.clear();
            proj_lines.extend_from_slice(&lines[..num_obst_lines]);
            for j in num_obst_lines..i {
                let determinant = det(lines[i].direction, lines[j].direction);
                let point = if determinant.abs() <= RVO_EPSILON {
                    // Line i and line j are parallel.
                    if lines[i].direction.dot(lines[j].direction) > 0.0 {
                        // They point in the same direction.
                        continue;
                    }
                    // They point in opposite directions.
                    0.5 * (lines[i].point + lines[j].point)
                } else {
                    lines[i].point
                        + (det(lines[j].direction, lines[i].point - lines[j].point) / determinant)
                            * lines[i].direction
                };
                proj_lines.push(Line {
                    point,
                    direction: (lines[j].direction - lines[i].direction).normalize(),
                });
            }
            let temp = *result;
            let opt = Vec2::new(-lines[i].direction.y, lines[i].direction.x);
            if linear_program2(proj_lines, radius, opt, true, result) < proj_lines.len() {
                // In principle this cannot happen: the result is by definition already in the
                // feasible region of this program. A failure is floating-point error; keep the
                // current result.
                *result = temp;
            }
            distance = det(lines[i].direction, lines[i].point - *result);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unconstrained_program_returns_the_clamped_preference() {
        let mut r = Vec2::ZERO;
        assert_eq!(
            linear_program2(&[], 2.0, Vec2::new(3.0, 4.0), false, &mut r),
            0
        );
        assert!((r - Vec2::new(1.2, 1.6)).length() < 1e-12);
        linear_program2(&[], 2.0, Vec2::new(0.5, 0.5), false, &mut r);
        assert_eq!(r, Vec2::new(0.5, 0.5));
    }

    #[test]
    fn a_single_half_plane_projects_the_preference() {
        // Permitted: y ≤ 0.5 (left of a line pointing in -x through (0, 0.5)).
        let line = Line {
            point: Vec2::new(0.0, 0.5),
            direction: Vec2::new(-1.0, 0.0),
        };
        let mut r = Vec2::ZERO;
        assert_eq!(
            linear_program2(&[line], 5.0, Vec2::new(1.0, 2.0), false, &mut r),
            1
        );
        assert!((r - Vec2::new(1.0, 0.5)).length() < 1e-12);
    }

    #[test]
    fn infeasible_program_falls_back_to_least_violation() {
        // y ≥ 1 and y ≤ -1 cannot both hold; the 3-D program settles in the middle.
        let up = Line {
            point: Vec2::new(0.0, 1.0),
            direction: Vec2::new(1.0, 0.0),
        };
        let down = Line {
            point: Vec2::new(0.0, -1.0),
            direction: Vec2::new(-1.0, 0.0),
        };
        let lines = [up, down];
        let mut r = Vec2::ZERO;
        let fail = linear_program2(&lines, 5.0, Vec2::new(0.0, 0.0), false, &mut r);
        assert_eq!(fail, 1);
        let mut scratch = Vec::new();
        linear_program3(&lines, 0, fail, 5.0, &mut r, &mut scratch);
        assert!(r.y.abs() < 1e-9, "{r}");
        assert!(r.length() <= 5.0 + 1e-9);
    }
}
