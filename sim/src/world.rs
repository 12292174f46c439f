//! The rapier world of a scenario: the bodies, the collision events they produce and the
//! clearance queries. Everything rapier (glam, `f32`) stays in this module and the loop;
//! the public types speak planner `Vec2` (`f64`).

use coati_model::trace::kind::Kind;
use coati_model::{Drive, Scenario, Shape, Vec2};
use rapier2d::parry::partitioning::{Bvh, BvhBuildStrategy};
use rapier2d::prelude::*;
use std::sync::Mutex;

/// The ids reports use for the four walls, in [`Body::Wall`] index order.
pub(crate) const WALL_IDS: [&str; 4] = ["wall-xmin", "wall-xmax", "wall-ymin", "wall-ymax"];

/// What a collider stands for, stored in its `user_data`. The derived order puts robots
/// first, so a sorted pair has its robot in front.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Body {
    Robot(usize),
    Static(usize),
    Dynamic(usize),
    Wall(usize),
}

impl Body {
    fn encode(self) -> u128 {
        let (tag, i) = match self {
            Body::Robot(i) => (1u128, i),
            Body::Static(i) => (2, i),
            Body::Dynamic(i) => (3, i),
            Body::Wall(i) => (4, i),
        };
        (tag << 64) | i as u128
    }

    fn decode(data: u128) -> Option<Body> {
        let i = (data & u64::MAX as u128) as usize;
        match data >> 64 {
            1 => Some(Body::Robot(i)),
            2 => Some(Body::Static(i)),
            3 => Some(Body::Dynamic(i)),
            4 => Some(Body::Wall(i)),
            _ => None,
        }
    }

    /// What a robot touching this body touches.
    pub(crate) fn kind(self) -> Kind {
        match self {
            Body::Robot(_) => Kind::Robot,
            Body::Static(_) => Kind::Static,
            Body::Dynamic(_) => Kind::Dynamic,
            Body::Wall(_) => Kind::Wall,
        }
    }

    pub(crate) fn id(self, scenario: &Scenario) -> &str {
        match self {
            Body::Robot(i) => &scenario.robots[i].id,
            Body::Static(i) => &scenario.static_obstacles[i].id,
            Body::Dynamic(i) => &scenario.dynamic_obstacles[i].id,
            Body::Wall(i) => WALL_IDS[i],
        }
    }
}

pub(crate) fn vector(p: Vec2) -> Vector {
    Vector::new(p.x as f32, p.y as f32)
}

pub(crate) fn vec2(v: Vector) -> Vec2 {
    Vec2::new(v.x as f64, v.y as f64)
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct RobotBody {
    pub body: RigidBodyHandle,
    pub radius: f64,
}

/// Collision-event transition reported by rapier during one physics step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Touch {
    pub started: bool,
    /// The pair, robot first (for two robots, the lower index first).
    pub pair: (Body, Body),
    /// Started: where the two touch (midpoint of the deepest contact's two points).
    pub point: Option<Vec2>,
}

/// Collects rapier's collision events; the loop drains it after every physics step.
#[derive(Default)]
pub(crate) struct Collisions {
    touches: Mutex<Vec<Touch>>,
}

impl Collisions {
    /// The transitions of the last physics step, in a fixed order (rapier's order already
    /// is deterministic; sorting keeps the trace independent of it).
    pub(crate) fn drain(&self, out: &mut Vec<Touch>) {
        let mut touches = self.touches.lock().unwrap_or_else(|e| e.into_inner());
        touches.sort_by(|x, y| x.pair.cmp(&y.pair).then(x.started.cmp(&y.started)));
        out.append(&mut touches);
    }
}

#[cfg(test)]
impl Collisions {
    pub(crate) fn push(&self, touch: Touch) {
        self.touches.lock().unwrap_or_else(|e| e.into_inner()).push(touch);
    }
}

impl EventHandler for Collisions {
    fn handle_collision_event(
        &self,
        _bodies: &RigidBodySet,
        colliders: &ColliderSet,
        event: CollisionEvent,
        contact_pair: Option<&ContactPair>,
    ) {
        let body = |h: ColliderHandle| colliders.get(h).and_then(|co| Body::decode(co.user_data));
        let (Some(b1), Some(b2)) = (body(event.collider1()), body(event.collider2())) else {
            return;
        };
        if !matches!(b1, Body::Robot(_)) && !matches!(b2, Body::Robot(_)) {
            return;
        }
        let pair = if b1 <= b2 { (b1, b2) } else { (b2, b1) };
        let point = if event.started() {
            contact_pair.and_then(|p| {
                let (_, contact) = p.find_deepest_contact()?;
                let co1 = colliders.get(p.collider1)?;
                let co2 = colliders.get(p.collider2)?;
                let w1 = vec2(*co1.position() * contact.local_p1);
                let w2 = vec2(*co2.position() * contact.local_p2);
                Some((w1 + w2) * 0.5)
            })
        } else {
            None
        };
        let touch = Touch { started: event.started(), pair, point };
        self.touches.lock().unwrap_or_else(|e| e.into_inner()).push(touch);
    }

    fn handle_contact_force_event(
        &self,
        _dt: Real,
        _bodies: &RigidBodySet,
        _colliders: &ColliderSet,
        _contact_pair: &ContactPair,
        _total_force_magnitude: Real,
    ) {
    }

    fn handle_soft_body_tear_event(&self, _soft_bodies: &SoftBodySet, _event: &SoftBodyTearEvent) {}
}

/// The rapier world and the clearance queries over it.
pub(crate) struct World {
    pub physics: PhysicsWorld,
    pub robots: Vec<RobotBody>,
    pub dynamics: Vec<RigidBodyHandle>,
    dynamic_colliders: Vec<ColliderHandle>,
    /// One BVH per obstacle kind, over the same collider set as the broad phase: a
    /// nearest-static query then never walks through robots and a nearest-dynamic query
    /// never through statics. Robots are found in the broad phase's own BVH, which rapier
    /// refits after every step.
    static_bvh: Bvh,
    wall_bvh: Bvh,
    dynamic_bvh: Bvh,
}

impl World {
    /// Builds the world of `scenario` with a physics step of `dt` (in steps) and robot
    /// bodies of the given density (mass per unit area), the robots at `starts` and the
    /// dynamic obstacles at `dynamic_starts` (the scenario's starts in the ideal run).
    pub(crate) fn new(
        scenario: &Scenario,
        dt: f64,
        density: f64,
        starts: &[Vec2],
        dynamic_starts: impl Iterator<Item = Vec2>,
    ) -> World {
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::ZERO;
        physics.integration_parameters.dt = dt as f32;

        let mut robots = Vec::with_capacity(scenario.robots.len());
        for (i, (r, &start)) in scenario.robots.iter().zip(starts).enumerate() {
            let body = RigidBodyBuilder::dynamic().translation(vector(start)).lock_rotations().can_sleep(false);
            // A differential robot's body turns, from its initial heading (`drive.rs`).
            let body = match &r.drive {
                Drive::Omni => body,
                Drive::Differential(d) => body.locked_axes(LockedAxes::empty()).rotation(d.heading as f32),
            };
            // Min combine: a frictionless robot stays frictionless against any surface.
            let collider = ColliderBuilder::ball(r.params.radius as f32)
                .density(density as f32)
                .friction(0.0)
                .friction_combine_rule(CoefficientCombineRule::Min)
                .restitution(0.0)
                .active_events(ActiveEvents::COLLISION_EVENTS)
                .user_data(Body::Robot(i).encode());
            let (body, _) = physics.insert(body, collider);
            robots.push(RobotBody { body, radius: r.params.radius });
        }

        let mut statics = Vec::with_capacity(scenario.static_obstacles.len());
        for (i, o) in scenario.static_obstacles.iter().enumerate() {
            let builder = match o.shape {
                Shape::Circle { center, radius } => ColliderBuilder::ball(radius as f32).translation(vector(center)),
                Shape::Rect { min, max } => {
                    let half = (max - min) * 0.5;
                    ColliderBuilder::cuboid(half.x as f32, half.y as f32).translation(vector((min + max) * 0.5))
                }
            };
            statics.push(physics.insert_collider(builder.user_data(Body::Static(i).encode()), None));
        }

        // Walls a few robot diameters thick, so nothing is pushed through one, and long
        // enough to close the corners. (World-sized walls would be huge leaves in the
        // broad phase's BVH and make every step's pair search several times slower.)
        let w = scenario.world;
        let size = w.size();
        let largest = scenario.robots.iter().map(|r| r.params.radius).fold(1.0, f64::max);
        let t = 2.0 * largest;
        let c = w.center();
        let walls = [
            (Vec2::new(w.min.x - t, c.y), Vec2::new(t, size.y * 0.5 + 2.0 * t)),
            (Vec2::new(w.max.x + t, c.y), Vec2::new(t, size.y * 0.5 + 2.0 * t)),
            (Vec2::new(c.x, w.min.y - t), Vec2::new(size.x * 0.5 + 2.0 * t, t)),
            (Vec2::new(c.x, w.max.y + t), Vec2::new(size.x * 0.5 + 2.0 * t, t)),
        ];
        let mut wall_colliders = Vec::with_capacity(4);
        for (i, (center, half)) in walls.into_iter().enumerate() {
            let builder = ColliderBuilder::cuboid(half.x as f32, half.y as f32)
                .translation(vector(center))
                .user_data(Body::Wall(i).encode());
            wall_colliders.push(physics.insert_collider(builder, None));
        }

        let mut dynamics = Vec::with_capacity(scenario.dynamic_obstacles.len());
        let mut dynamic_colliders = Vec::with_capacity(scenario.dynamic_obstacles.len());
        for (i, (d, start)) in scenario.dynamic_obstacles.iter().zip(dynamic_starts).enumerate() {
            let body = RigidBodyBuilder::kinematic_position_based().translation(vector(start)).can_sleep(false);
            let collider = ColliderBuilder::ball(d.radius as f32)
                .friction(0.0)
                .restitution(0.0)
                .user_data(Body::Dynamic(i).encode());
            let (body, collider) = physics.insert(body, collider);
            dynamics.push(body);
            dynamic_colliders.push(collider);
        }

        let static_bvh = bvh_of(&physics.colliders, &statics);
        let wall_bvh = bvh_of(&physics.colliders, &wall_colliders);
        let dynamic_bvh = bvh_of(&physics.colliders, &dynamic_colliders);
        World { physics, robots, dynamics, dynamic_colliders, static_bvh, wall_bvh, dynamic_bvh }
    }

    /// Runs one physics step, reporting collision transitions to `events`.
    pub(crate) fn step(&mut self, events: &Collisions) {
        self.physics.step_with_events(&(), events);
    }

    /// Brings the dynamic obstacles' BVH to their current positions (once per step,
    /// before the clearance queries).
    pub(crate) fn refit_dynamics(&mut self) {
        self.dynamic_bvh = bvh_of(&self.physics.colliders, &self.dynamic_colliders);
    }

    pub(crate) fn robot_position(&self, i: usize) -> Vec2 {
        vec2(self.physics.bodies[self.robots[i].body].translation())
    }

    pub(crate) fn robot_velocity(&self, i: usize) -> Vec2 {
        vec2(self.physics.bodies[self.robots[i].body].linvel())
    }

    /// Clearance from robot `i` to the nearest thing of `kind` and what that thing is, or
    /// `None` when there is nothing of that kind. For a ball robot: the signed distance
    /// from its centre to the other shape's surface (negative inside) minus its radius.
    pub(crate) fn clearance(&self, i: usize, kind: Kind) -> Option<(f64, Body)> {
        let robot = self.robots[i];
        let query = self.query(i, kind);
        if query.bvh.is_empty() {
            return None;
        }
        let centre = self.physics.bodies[robot.body].translation();
        let c = vec2(centre);
        // A solid projection finds any shape that contains the centre (distance 0) before
        // anything outside; only then is the costlier deepest-containing search needed.
        // Outside every shape, solid and surface projections are the same.
        let (handle, proj) = query.project_point(centre, Real::MAX, true)?;
        let (signed, handle) = if proj.is_inside {
            let mut deepest: Option<(f64, ColliderHandle)> = None;
            for (h, co) in query.intersect_point(centre) {
                let surface = co.shape().project_point(co.position(), centre, false);
                let depth = vec2(surface.point).dist(c);
                if deepest.is_none_or(|(d, _)| depth > d) {
                    deepest = Some((depth, h));
                }
            }
            let (depth, h) = deepest.unwrap_or((0.0, handle));
            (-depth, h)
        } else {
            (vec2(proj.point).dist(c), handle)
        };
        let body = self.physics.colliders.get(handle).and_then(|co| Body::decode(co.user_data))?;
        Some((signed - robot.radius, body))
    }
}

impl World {
    /// The query pipeline for things of `kind` seen from robot `i`: robots in the broad
    /// phase's own BVH (robot `i` left out), every other kind in its own BVH.
    fn query(&self, i: usize, kind: Kind) -> QueryPipeline<'_> {
        let base = match kind {
            Kind::Robot => QueryFilter::only_dynamic().exclude_rigid_body(self.robots[i].body),
            _ => QueryFilter::default(),
        };
        let broad = self.physics.query_pipeline_with_filter(base);
        match kind {
            Kind::Robot => broad,
            Kind::Static => QueryPipeline { bvh: &self.static_bvh, ..broad },
            Kind::Dynamic => QueryPipeline { bvh: &self.dynamic_bvh, ..broad },
            Kind::Wall => QueryPipeline { bvh: &self.wall_bvh, ..broad },
        }
    }

    /// Into `out`, the bodies of `kind` (other than robot `i`) whose boxes in the broad
    /// phase meet the box `lo..hi`: every one that can come nearer than that box allows.
    pub(crate) fn near(&self, i: usize, kind: Kind, lo: Vec2, hi: Vec2, out: &mut Vec<Body>) {
        out.clear();
        let query = self.query(i, kind);
        // Widened a little, so that rounding to f32 can only make the box larger.
        let slack = Vec2::new(1e-3, 1e-3);
        let aabb = Aabb::new(vector(lo - slack), vector(hi + slack));
        out.extend(query.intersect_aabb_conservative(aabb).filter_map(|(_, co)| Body::decode(co.user_data)));
        // The BVH's order is the tree's; a fixed order keeps ties deterministic and readable.
        out.sort();
    }
}

/// A BVH over `handles`, with each leaf keyed by its collider's index as the query
/// pipeline expects.
fn bvh_of(colliders: &ColliderSet, handles: &[ColliderHandle]) -> Bvh {
    let leaves: Vec<(usize, _)> = handles
        .iter()
        .filter_map(|&h| colliders.get(h).map(|co| (h.into_raw_parts().0 as usize, co.compute_aabb())))
        .collect();
    // parry 0.31's `from_iter` files one or two leaves under keys 0 and 1 whatever their
    // ids are (and panics on others): small sets are inserted one by one instead.
    if leaves.len() > 2 {
        Bvh::from_iter(BvhBuildStrategy::Binned, leaves)
    } else {
        let mut bvh = Bvh::new();
        for (id, aabb) in leaves {
            bvh.insert(aabb, id as u32);
        }
        bvh
    }
}
