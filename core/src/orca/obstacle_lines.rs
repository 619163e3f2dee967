//! RVO2's obstacle ORCA lines (`Agent::computeNewVelocity`'s first half): for each obstacle
//! edge near the agent, the half-plane of velocities that keep it clear within the obstacle
//! time horizon, with legs, cut-off circles and foreign legs as RVO2 has them.

use super::{AgentState, Line, Obstacles, Orca, OrcaParams, RVO_EPSILON, left_leg, right_leg};
use crate::geometry::{Vec2, det};

impl Orca {
    /// RVO2's obstacle lines for `agent`, from its obstacle neighbours, appended to the lines.
    #[inline]
    pub(super) fn add_obstacle_lines(
        &mut self,
        agent: &AgentState,
        obstacles: &Obstacles,
        params: &OrcaParams,
    ) {
        let inv_time_horizon_obst = 1.0 / params.time_horizon_obst;
        let radius = agent.radius;
        let radius_sq = radius * radius;
        let position = agent.position;
        let velocity = agent.velocity;

        for k in 0..self.obstacle_neighbors.len() {
            let mut obstacle1 = *obstacles.vertex(self.obstacle_neighbors[k].1);
            let mut obstacle2 = *obstacles.vertex(obstacle1.next);
            let relative_position1 = obstacle1.point - position;
            let relative_position2 = obstacle2.point - position;

            // Is the velocity obstacle of this edge already covered by earlier lines?
            let already_covered = self.lines.iter().any(|line| {
                det(
                    inv_time_horizon_obst * relative_position1 - line.point,
                    line.direction,
                ) - inv_time_horizon_obst * radius
                    >= -RVO_EPSILON
                    && det(
                        inv_time_horizon_obst * relative_position2 - line.point,
                        line.direction,
                    ) - inv_time_horizon_obst * radius
                        >= -RVO_EPSILON
            });
            if already_covered {
                continue;
            }

            // Not yet covered. Check for collisions.
            let dist_sq1 = relative_position1.length_squared();
            let dist_sq2 = relative_position2.length_squared();
            let obstacle_vector = obstacle2.point - obstacle1.point;
            let s = (-relative_position1).dot(obstacle_vector) / obstacle_vector.length_squared();
            let dist_sq_line = (-relative_position1 - s * obstacle_vector).length_squared();

            if s < 0.0 && dist_sq1 <= radius_sq {
                // Collision with the left vertex. Ignore if non-convex.
                if obstacle1.is_convex {
                    self.lines.push(Line {
                        point: Vec2::ZERO,
                        direction: Vec2::new(-relative_position1.y, relative_position1.x)
                            .normalize(),
                    });
                }
                continue;
            } else if s > 1.0 && dist_sq2 <= radius_sq {
                // Collision with the right vertex. Ignore if non-convex or if the
                // neighbouring edge will take care of it.
                if obstacle2.is_convex && det(relative_position2, obstacle2.unit_dir) >= 0.0 {
                    self.lines.push(Line {
                        point: Vec2::ZERO,
                        direction: Vec2::new(-relative_position2.y, relative_position2.x)
                            .normalize(),
                    });
                }
                continue;
            } else if (0.0..=1.0).contains(&s) && dist_sq_line <= radius_sq {
                // Collision with the edge.
                self.lines.push(Line {
                    point: Vec2::ZERO,
                    direction: -obstacle1.unit_dir,
                });
                continue;
            }

            // No collision. Compute the legs. When viewed obliquely both legs can come from a
            // single vertex. Legs extend the cut-off line at non-convex vertices.
            let mut left_leg_direction;
            let mut right_leg_direction;
            let same_vertex;

            if s < 0.0 && dist_sq_line <= radius_sq {
                // Seen obliquely: the left vertex defines the velocity obstacle.
                if !obstacle1.is_convex {
                    continue;
                }
                obstacle2 = obstacle1;
                same_vertex = true;
                let leg1 = (dist_sq1 - radius_sq).sqrt();
                left_leg_direction = left_leg(relative_position1, leg1, radius, dist_sq1);
                right_leg_direction = right_leg(relative_position1, leg1, radius, dist_sq1);
            } else if s > 1.0 && dist_sq_line <= radius_sq {
                // Seen obliquely: the right vertex defines the velocity obstacle.
                if !obstacle2.is_convex {
                    continue;
                }
                obstacle1 = obstacle2;
                same_vertex = true;
                let leg2 = (dist_sq2 - radius_sq).sqrt();
                left_leg_direction = left_leg(relative_position2, leg2, radius, dist_sq2);
                right_leg_direction = right_leg(relative_position2, leg2, radius, dist_sq2);
            } else {
                // The usual situation.
                same_vertex = false;
                left_leg_direction = if obstacle1.is_convex {
                    let leg1 = (dist_sq1 - radius_sq).sqrt();
                    left_leg(relative_position1, leg1, radius, dist_sq1)
                } else {
                    // Left vertex non-convex: the left leg extends the cut-off line.
                    -obstacle1.unit_dir
                };
                right_leg_direction = if obstacle2.is_convex {
                    let leg2 = (dist_sq2 - radius_sq).sqrt();
                    right_leg(relative_position2, leg2, radius, dist_sq2)
                } else {
                    // Right vertex non-convex: the right leg extends the cut-off line.
                    obstacle1.unit_dir
                };
            }

            // Legs can never point into the neighbouring edge at a convex vertex; take the
            // neighbouring edge's cut-off line instead. If the velocity is projected on such a
            // "foreign" leg, no constraint is added.
            let left_neighbor = obstacles.vertex(obstacle1.prev);
            let mut is_left_leg_foreign = false;
            let mut is_right_leg_foreign = false;
            if obstacle1.is_convex && det(left_leg_direction, -left_neighbor.unit_dir) >= 0.0 {
                // The left leg points into the obstacle.
                left_leg_direction = -left_neighbor.unit_dir;
                is_left_leg_foreign = true;
            }
            if obstacle2.is_convex && det(right_leg_direction, obstacle2.unit_dir) <= 0.0 {
                // The right leg points into the obstacle.
                right_leg_direction = obstacle2.unit_dir;
                is_right_leg_foreign = true;
            }

            // Cut-off centres.
            let left_cutoff = inv_time_horizon_obst * (obstacle1.point - position);
            let right_cutoff = inv_time_horizon_obst * (obstacle2.point - position);
            let cutoff_vec = right_cutoff - left_cutoff;

            // Project the current velocity on the velocity obstacle: on a cut-off circle?
            let t = if same_vertex {
                0.5
            } else {
                (velocity - left_cutoff).dot(cutoff_vec) / cutoff_vec.length_squared()
            };
            let t_left = (velocity - left_cutoff).dot(left_leg_direction);
            let t_right = (velocity - right_cutoff).dot(right_leg_direction);

            if (t < 0.0 && t_left < 0.0) || (same_vertex && t_left < 0.0 && t_right < 0.0) {
                // Project on the left cut-off circle.
                let unit_w = (velocity - left_cutoff).normalize();
                self.lines.push(Line {
                    direction: Vec2::new(unit_w.y, -unit_w.x),
                    point: left_cutoff + radius * inv_time_horizon_obst * unit_w,
                });
                continue;
            } else if t > 1.0 && t_right < 0.0 {
                // Project on the right cut-off circle.
                let unit_w = (velocity - right_cutoff).normalize();
                self.lines.push(Line {
                    direction: Vec2::new(unit_w.y, -unit_w.x),
                    point: right_cutoff + radius * inv_time_horizon_obst * unit_w,
                });
                continue;
            }

            // Project on the left leg, the right leg or the cut-off line, whichever is closest
            // to the velocity.
            let dist_sq_cutoff = if !(0.0..=1.0).contains(&t) || same_vertex {
                f64::INFINITY
            } else {
                (velocity - (left_cutoff + t * cutoff_vec)).length_squared()
            };
            let dist_sq_left = if t_left < 0.0 {
                f64::INFINITY
            } else {
                (velocity - (left_cutoff + t_left * left_leg_direction)).length_squared()
            };
            let dist_sq_right = if t_right < 0.0 {
                f64::INFINITY
            } else {
                (velocity - (right_cutoff + t_right * right_leg_direction)).length_squared()
            };

            if dist_sq_cutoff <= dist_sq_left && dist_sq_cutoff <= dist_sq_right {
                // Project on the cut-off line.
                let direction = -obstacle1.unit_dir;
                self.lines.push(Line {
                    direction,
                    point: left_cutoff
                        + radius * inv_time_horizon_obst * Vec2::new(-direction.y, direction.x),
                });
            } else if dist_sq_left <= dist_sq_right {
                // Project on the left leg.
                if is_left_leg_foreign {
                    continue;
                }
                let direction = left_leg_direction;
                self.lines.push(Line {
                    direction,
                    point: left_cutoff
                        + radius * inv_time_horizon_obst * Vec2::new(-direction.y, direction.x),
                });
            } else {
                // Project on the right leg.
                if is_right_leg_foreign {
                    continue;
                }
                let direction = -right_leg_direction;
                self.lines.push(Line {
                    direction,
                    point: right_cutoff
                        + radius * inv_time_horizon_obst * Vec2::new(-direction.y, direction.x),
                });
            }
        }
    }
}
