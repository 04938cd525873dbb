//! Ray casting against a room: the box of floor, walls and ceiling, and
//! obstacles built from boxes, vertical cylinders and spheres, each
//! obstacle behind its own bounding box.

use super::room::{Facing, ObstacleKind, Rgb, Room};

/// A 3-D vector.
pub type V3 = [f64; 3];

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
/// Dot product.
pub fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
/// a + t b.
pub fn along(a: V3, t: f64, b: V3) -> V3 {
    [a[0] + t * b[0], a[1] + t * b[1], a[2] + t * b[2]]
}
/// Unit vector.
pub fn unit(a: V3) -> V3 {
    let n = dot(a, a).sqrt();
    [a[0] / n, a[1] / n, a[2] / n]
}

/// What a ray hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Surface {
    /// The floor.
    Floor,
    /// The ceiling.
    Ceiling,
    /// A wall: 0 north (y = depth), 1 east (x = width), 2 south (y = 0), 3 west (x = 0).
    Wall(usize),
    /// An obstacle part, with its colour.
    Obstacle(Rgb),
    /// An interior wall (partition, a doorway's lintel), with its paint:
    /// drawn as a wall, skirting included.
    Partition(Rgb),
}

/// A hit: distance, point, normal, surface.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    /// Ray parameter.
    pub t: f64,
    /// Point.
    pub point: V3,
    /// Unit normal facing the ray.
    pub normal: V3,
    /// Surface.
    pub surface: Surface,
}

/// One part of an obstacle.
#[derive(Clone, Copy, Debug)]
pub(super) enum Shape {
    Aabb {
        min: V3,
        max: V3,
    },
    Cylinder {
        c: [f64; 2],
        r: f64,
        z0: f64,
        z1: f64,
    },
    Sphere {
        c: V3,
        r: f64,
    },
}

#[derive(Clone, Debug)]
struct Group {
    min: V3,
    max: V3,
    parts: Vec<Shape>,
    surface: Surface,
    kind: ObstacleKind,
}

/// A room made ready for ray casting.
#[derive(Clone, Debug)]
pub struct World {
    /// Width, depth, height.
    pub size: V3,
    groups: Vec<Group>,
}

/// One part's bounding sphere seen from an eye: the unit direction to
/// its centre and its angular radius.
#[derive(Clone, Copy, Debug)]
struct Seen {
    dir: V3,
    phi: f64,
    cos_phi: f64,
    sin_phi: f64,
}

impl Seen {
    /// A part always tested (the eye at or in its sphere).
    const ALWAYS: Seen = Seen {
        dir: [0.0; 3],
        phi: std::f64::consts::PI,
        cos_phi: -1.0,
        sin_phi: 0.0,
    };
}

/// The obstacles' parts as seen from one eye (see [`World::view`]).
#[derive(Clone, Debug)]
pub struct View {
    eye: V3,
    parts: Vec<Vec<Seen>>,
}

/// The obstacle parts a bundle of rays from one eye may reach (see
/// [`World::reachable`]); reused from bundle to bundle.
#[derive(Clone, Debug, Default)]
pub struct Reach {
    eye: V3,
    /// Obstacle index and mask of its parts (bit 31: parts 31 and up).
    parts: Vec<(usize, u32)>,
}

const EPS: f64 = 1e-9;

fn slab(o: V3, d: V3, min: V3, max: V3) -> Option<(f64, usize)> {
    let (mut near, mut far, mut axis) = (f64::NEG_INFINITY, f64::INFINITY, 0);
    for i in 0..3 {
        if d[i].abs() < EPS {
            if o[i] < min[i] || o[i] > max[i] {
                return None;
            }
            continue;
        }
        let (mut a, mut b) = ((min[i] - o[i]) / d[i], (max[i] - o[i]) / d[i]);
        if a > b {
            std::mem::swap(&mut a, &mut b);
        }
        if a > near {
            near = a;
            axis = i;
        }
        far = far.min(b);
    }
    (near <= far && near > EPS).then_some((near, axis))
}

fn shape_hit(shape: &Shape, o: V3, d: V3) -> Option<(f64, V3)> {
    match *shape {
        Shape::Aabb { min, max } => slab(o, d, min, max).map(|(t, axis)| {
            let mut n = [0.0; 3];
            n[axis] = -d[axis].signum();
            (t, n)
        }),
        Shape::Cylinder { c, r, z0, z1 } => {
            let mut best: Option<(f64, V3)> = None;
            let (px, py) = (o[0] - c[0], o[1] - c[1]);
            let a = d[0] * d[0] + d[1] * d[1];
            if a > EPS {
                let b = 2.0 * (px * d[0] + py * d[1]);
                let cc = px * px + py * py - r * r;
                let disc = b * b - 4.0 * a * cc;
                if disc >= 0.0 {
                    let t = (-b - disc.sqrt()) / (2.0 * a);
                    let z = o[2] + t * d[2];
                    if t > EPS && z >= z0 && z <= z1 {
                        best = Some((t, [(px + t * d[0]) / r, (py + t * d[1]) / r, 0.0]));
                    }
                }
            }
            if d[2] < -EPS {
                let t = (z1 - o[2]) / d[2];
                let (x, y) = (px + t * d[0], py + t * d[1]);
                if t > EPS && x * x + y * y <= r * r && best.is_none_or(|(bt, _)| t < bt) {
                    best = Some((t, [0.0, 0.0, 1.0]));
                }
            }
            best
        }
        Shape::Sphere { c, r } => {
            let oc = sub(o, c);
            let b = dot(oc, d);
            let cc = dot(oc, oc) - r * r;
            let disc = b * b - dot(d, d) * cc;
            if disc < 0.0 {
                return None;
            }
            let t = (-b - disc.sqrt()) / dot(d, d);
            (t > EPS).then(|| (t, unit(sub(along(o, t, d), c))))
        }
    }
}

fn aabb(min: V3, max: V3) -> Shape {
    Shape::Aabb { min, max }
}

impl World {
    /// Builds the obstacles' parts and bounds.
    pub fn new(room: &Room) -> World {
        let groups = room
            .obstacles
            .iter()
            .map(|o| {
                let ([x, y], [w, d, h]) = (o.at, o.size);
                let (x0, x1, y0, y1) = (x - w / 2.0, x + w / 2.0, y - d / 2.0, y + d / 2.0);
                let legs = |t: f64, top: f64| -> Vec<Shape> {
                    [(x0, y0), (x1 - t, y0), (x0, y1 - t), (x1 - t, y1 - t)]
                        .iter()
                        .map(|&(lx, ly)| aabb([lx, ly, 0.0], [lx + t, ly + t, top]))
                        .collect()
                };
                let parts = match o.kind {
                    ObstacleKind::Chair if o.facing != Facing::South => {
                        super::furniture::parts(o, room.size[2]).unwrap_or_default()
                    }
                    ObstacleKind::Shelf
                    | ObstacleKind::Sofa
                    | ObstacleKind::Desk
                    | ObstacleKind::Bin
                    | ObstacleKind::Lamp
                    | ObstacleKind::Person
                    | ObstacleKind::Partition
                    | ObstacleKind::Doorway => {
                        super::furniture::parts(o, room.size[2]).unwrap_or_default()
                    }
                    ObstacleKind::Box => vec![aabb([x0, y0, 0.0], [x1, y1, h])],
                    ObstacleKind::Cylinder => vec![Shape::Cylinder {
                        c: [x, y],
                        r: w / 2.0,
                        z0: 0.0,
                        z1: h,
                    }],
                    ObstacleKind::Chair => {
                        let seat = 0.5 * h;
                        let mut p = legs(0.04, seat);
                        p.push(aabb([x0, y0, seat], [x1, y1, seat + 0.05]));
                        p.push(aabb([x0, y1 - 0.05, seat + 0.05], [x1, y1, h]));
                        p
                    }
                    ObstacleKind::Table => {
                        let mut p = legs(0.05, h - 0.04);
                        p.push(aabb([x0, y0, h - 0.04], [x1, y1, h]));
                        p
                    }
                    ObstacleKind::Plant => {
                        let pot = 0.35 * h;
                        let crown = (w / 2.0).min(0.35 * h);
                        vec![
                            Shape::Cylinder {
                                c: [x, y],
                                r: w / 3.0,
                                z0: 0.0,
                                z1: pot,
                            },
                            Shape::Cylinder {
                                c: [x, y],
                                r: 0.02,
                                z0: pot,
                                z1: h - crown,
                            },
                            Shape::Sphere {
                                c: [x, y, h - crown],
                                r: crown,
                            },
                        ]
                    }
                };
                let (min, max) = super::furniture::bounds(&parts, [x0, y0, 0.0], [x1, y1, h]);
                let surface = if o.kind.is_wall() {
                    Surface::Partition(o.colour)
                } else {
                    Surface::Obstacle(o.colour)
                };
                Group {
                    min,
                    max,
                    parts,
                    surface,
                    kind: o.kind,
                }
            })
            .collect();
        World {
            size: room.size,
            groups,
        }
    }

    /// The nearest hit of a ray starting inside the room.
    pub fn cast(&self, o: V3, d: V3) -> Hit {
        self.nearest(o, d, (0..self.groups.len()).map(|g| (g, u32::MAX)))
    }

    /// As [`World::cast`] from the eye of `reach`, testing only the
    /// obstacle parts `reach` lists. With the list [`World::reachable`]
    /// gives for a bundle of rays holding `d`, the hit is the one `cast`
    /// finds, bit for bit: the parts left out are certainly missed.
    pub fn cast_among(&self, d: V3, reach: &Reach) -> Hit {
        self.nearest(reach.eye, d, reach.parts.iter().copied())
    }

    /// The bounding spheres of the obstacles' parts as seen from `eye`, for
    /// [`World::reachable`] (one per frame and camera).
    pub fn view(&self, eye: V3) -> View {
        let parts = self
            .groups
            .iter()
            .map(|g| {
                g.parts
                    .iter()
                    .map(|p| {
                        let (c, r) = match *p {
                            Shape::Aabb { min, max } => {
                                let half = [0, 1, 2].map(|k| 0.5 * (max[k] - min[k]));
                                (
                                    [0, 1, 2].map(|k| 0.5 * (min[k] + max[k])),
                                    dot(half, half).sqrt(),
                                )
                            }
                            Shape::Cylinder { c, r, z0, z1 } => {
                                let hz = 0.5 * (z1 - z0);
                                ([c[0], c[1], 0.5 * (z0 + z1)], (r * r + hz * hz).sqrt())
                            }
                            Shape::Sphere { c, r } => (c, r),
                        };
                        let v = sub(c, eye);
                        let l = dot(v, v).sqrt();
                        // Outside the sphere by a clear gap, else always kept.
                        if l > r + 1e-6 && l.is_finite() {
                            let phi = (r / l).min(1.0).asin();
                            Seen {
                                dir: v.map(|x| x / l),
                                phi,
                                cos_phi: phi.cos(),
                                sin_phi: phi.sin(),
                            }
                        } else {
                            Seen::ALWAYS
                        }
                    })
                    .collect()
            })
            .collect();
        View { eye, parts }
    }

    /// Writes into `out` the obstacle parts whose bounding spheres some ray
    /// from the view's eye along one of `dirs` may reach. Conservative: a
    /// left-out part lies outside the cone of the rays by a margin far
    /// above rounding, so its own test would miss every one of them, and
    /// [`World::cast_among`] with this list gives [`World::cast`]'s hits.
    pub fn reachable(&self, view: &View, dirs: &[V3], out: &mut Reach) {
        out.eye = view.eye;
        out.parts.clear();
        let all = |out: &mut Reach| {
            out.parts
                .extend(self.groups.iter().enumerate().map(|(i, g)| {
                    (
                        i,
                        if g.parts.len() >= 32 {
                            u32::MAX
                        } else {
                            (1u32 << g.parts.len()) - 1
                        },
                    )
                }))
        };
        // The bundle's cone: around its middle ray, as wide as its widest ray.
        let Some(&mid) = dirs.get(dirs.len() / 2) else {
            return;
        };
        let mn = dot(mid, mid).sqrt();
        // Short (or non-finite) directions make the slab test's
        // parallel-axis threshold a wide angle: no culling then.
        if !(mn >= 1e-3 && mn.is_finite()) {
            return all(out);
        }
        let a = mid.map(|v| v / mn);
        // The smallest cos^2 of a ray's angle to the axis, as a fraction.
        let (mut num, mut den) = (1.0, 1.0);
        for d in dirs {
            let (dd, ad) = (dot(*d, *d), dot(a, *d));
            if !(dd >= 1e-6 && dd.is_finite() && ad > 0.0) {
                return all(out);
            }
            if ad * ad * den < num * dd {
                (num, den) = (ad * ad, dd);
            }
        }
        // Angular margin: far above rounding, and above the 1e-9 / 1e-3
        // radians the slab test's parallel-axis threshold may add.
        const MARGIN: f64 = 1e-4;
        let theta = (num / den).sqrt().min(1.0).acos() + MARGIN;
        let (ct, st) = (theta.cos(), theta.sin());
        for (i, parts) in view.parts.iter().enumerate() {
            let mut mask = 0u32;
            for (k, p) in parts.iter().enumerate() {
                // Kept unless the sphere is clearly outside the widened cone
                // (NaN keeps it); past 32 parts every part is kept.
                let (c, bound) = (dot(a, p.dir), ct * p.cos_phi - st * p.sin_phi);
                let keep = k >= 32
                    || theta + p.phi >= std::f64::consts::PI
                    || c >= bound
                    || c.is_nan()
                    || bound.is_nan();
                if keep {
                    mask |= 1u32 << k.min(31);
                }
            }
            if parts.len() > 32 && mask != 0 {
                mask = u32::MAX;
            }
            if mask != 0 {
                out.parts.push((i, mask));
            }
        }
    }

    /// The nearest hit among the room's box and the obstacles `groups`
    /// (ascending), in the order and with the operations `cast` always had.
    /// `groups` pairs an obstacle's index with a mask of the parts to test
    /// (bit k: part k; bit 31 stands for parts 31 and up).
    fn nearest(&self, o: V3, d: V3, groups: impl Iterator<Item = (usize, u32)>) -> Hit {
        // Exit of the room's box.
        let (mut t_room, mut surface, mut normal) =
            (f64::INFINITY, Surface::Floor, [0.0, 0.0, 1.0]);
        // Per axis only the face the ray moves towards can be its exit.
        let walls_pos = [Surface::Wall(1), Surface::Wall(0), Surface::Ceiling];
        let walls_neg = [Surface::Wall(3), Surface::Wall(2), Surface::Floor];
        for axis in 0..3 {
            if d[axis].abs() < EPS {
                continue;
            }
            let (at, s) = if d[axis] > 0.0 {
                (self.size[axis], walls_pos[axis])
            } else {
                (0.0, walls_neg[axis])
            };
            let t = (at - o[axis]) / d[axis];
            if t > EPS && t < t_room {
                t_room = t;
                surface = s;
                normal = [0.0; 3];
                normal[axis] = -d[axis].signum();
            }
        }
        let mut best = Hit {
            t: t_room,
            point: along(o, t_room, d),
            normal,
            surface,
        };
        for (gi, mask) in groups {
            let g = &self.groups[gi];
            let inside = (0..3).all(|i| o[i] >= g.min[i] && o[i] <= g.max[i]);
            if !inside && slab(o, d, g.min, g.max).is_none_or(|(t, _)| t >= best.t) {
                continue;
            }
            for (k, p) in g.parts.iter().enumerate() {
                if mask & (1u32 << k.min(31)) == 0 {
                    continue;
                }
                if let Some((t, n)) = shape_hit(p, o, d) {
                    if t < best.t {
                        let n = if dot(n, d) > 0.0 {
                            [-n[0], -n[1], -n[2]]
                        } else {
                            n
                        };
                        best = Hit {
                            t,
                            point: along(o, t, d),
                            normal: n,
                            surface: g.surface,
                        };
                    }
                }
            }
        }
        best
    }
}

/// The drone's body for collisions: a square footprint (the AR.Drone 2
/// with its indoor hull is 517 x 517 mm) turned with the heading, and a
/// vertical extent around its centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    /// Centre x, y, z (z: height above the floor), metres.
    pub centre: V3,
    /// Heading, degrees (0 along +y, 90 along +x).
    pub yaw_deg: f64,
    /// Half the side of the square footprint, metres.
    pub half_side: f64,
    /// Half the height, metres.
    pub half_height: f64,
}

/// What a body touches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Contact {
    /// A wall: 0 north, 1 east, 2 south, 3 west (as [`Surface::Wall`]).
    Wall(usize),
    /// The obstacle of this index in the room's list.
    Obstacle(usize),
}

impl Body {
    /// The footprint's corners, anticlockwise.
    pub fn corners(&self) -> [[f64; 2]; 4] {
        let a = self.yaw_deg.to_radians();
        let (f, r) = ([a.sin(), a.cos()], [a.cos(), -a.sin()]);
        let s = self.half_side;
        [(1.0, 1.0), (1.0, -1.0), (-1.0, -1.0), (-1.0, 1.0)].map(|(i, j)| {
            [
                self.centre[0] + s * (i * f[0] + j * r[0]),
                self.centre[1] + s * (i * f[1] + j * r[1]),
            ]
        })
    }

    /// The squared horizontal distance from a point to the footprint.
    fn distance2(&self, p: [f64; 2]) -> f64 {
        let a = self.yaw_deg.to_radians();
        let (dx, dy) = (p[0] - self.centre[0], p[1] - self.centre[1]);
        // Coordinates along the body's forward and right axes.
        let u = dx * a.sin() + dy * a.cos();
        let v = dx * a.cos() - dy * a.sin();
        let cu = (u.abs() - self.half_side).max(0.0);
        let cv = (v.abs() - self.half_side).max(0.0);
        cu * cu + cv * cv
    }

    /// Whether the footprint overlaps an axis-aligned rectangle (separating axes).
    fn overlaps_rect(&self, min: [f64; 2], max: [f64; 2]) -> bool {
        let corners = self.corners();
        let rect = [
            [min[0], min[1]],
            [max[0], min[1]],
            [max[0], max[1]],
            [min[0], max[1]],
        ];
        let a = self.yaw_deg.to_radians();
        let axes = [
            [1.0, 0.0],
            [0.0, 1.0],
            [a.sin(), a.cos()],
            [a.cos(), -a.sin()],
        ];
        axes.iter().all(|ax| {
            let project = |ps: &[[f64; 2]; 4]| {
                ps.iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                        let d = p[0] * ax[0] + p[1] * ax[1];
                        (lo.min(d), hi.max(d))
                    })
            };
            let (a0, a1) = project(&corners);
            let (b0, b1) = project(&rect);
            a0 <= b1 && b0 <= a1
        })
    }

    fn z_range(&self) -> (f64, f64) {
        (
            self.centre[2] - self.half_height,
            self.centre[2] + self.half_height,
        )
    }
}

fn shape_touches(shape: &Shape, body: &Body) -> bool {
    let (z0, z1) = body.z_range();
    match *shape {
        Shape::Aabb { min, max } => {
            z1 >= min[2] && z0 <= max[2] && body.overlaps_rect([min[0], min[1]], [max[0], max[1]])
        }
        Shape::Cylinder {
            c,
            r,
            z0: c0,
            z1: c1,
        } => z1 >= c0 && z0 <= c1 && body.distance2(c) <= r * r,
        Shape::Sphere { c, r } => {
            // The sphere's widest slice within the body's height.
            let dz = if c[2] < z0 {
                z0 - c[2]
            } else if c[2] > z1 {
                c[2] - z1
            } else {
                0.0
            };
            dz < r && body.distance2([c[0], c[1]]) <= r * r - dz * dz
        }
    }
}

impl World {
    /// The first thing the body touches: a wall (a footprint corner outside
    /// the room), else the first obstacle whose parts it overlaps.
    pub fn contact(&self, body: &Body) -> Option<Contact> {
        for c in body.corners() {
            if c[1] > self.size[1] {
                return Some(Contact::Wall(0));
            }
            if c[0] > self.size[0] {
                return Some(Contact::Wall(1));
            }
            if c[1] < 0.0 {
                return Some(Contact::Wall(2));
            }
            if c[0] < 0.0 {
                return Some(Contact::Wall(3));
            }
        }
        self.groups
            .iter()
            .position(|g| g.parts.iter().any(|p| shape_touches(p, body)))
            .map(Contact::Obstacle)
    }

    /// The lowest bottom, metres above the floor, of the parts of obstacle
    /// `index` that the body touches (None: it touches none of them). A
    /// part that starts above the floor (a table top, a seat, a crown of
    /// leaves) stands over floor the front camera can see beneath it.
    pub fn lowest_touched(&self, body: &Body, index: usize) -> Option<f64> {
        let bottom = |p: &Shape| match *p {
            Shape::Aabb { min, .. } => min[2],
            Shape::Cylinder { z0, .. } => z0,
            Shape::Sphere { c, r } => c[2] - r,
        };
        self.groups
            .get(index)?
            .parts
            .iter()
            .filter(|p| shape_touches(p, body))
            .map(bottom)
            .min_by(f64::total_cmp)
    }
}

/// What a contact touched, by kind: an outer wall, an interior wall
/// (`partition`, a `doorway`'s lintel) or a kind of furniture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ContactKind {
    /// An outer wall: 0 north, 1 east, 2 south, 3 west.
    Wall(usize),
    /// An obstacle of this kind.
    Obstacle(ObstacleKind),
}

impl ContactKind {
    /// Its name in reports: `north wall`, `partition wall`, `doorway`, `shelf`, ...
    pub fn name(self) -> String {
        match self {
            ContactKind::Wall(k) => {
                format!("{} wall", ["north", "east", "south", "west"][k.min(3)])
            }
            ContactKind::Obstacle(ObstacleKind::Partition) => "partition wall".into(),
            ContactKind::Obstacle(k) => k.name(),
        }
    }
}

impl World {
    /// The kind of what a contact names (None: an obstacle index this world does not have).
    pub fn kind_of(&self, contact: Contact) -> Option<ContactKind> {
        match contact {
            Contact::Wall(k) => Some(ContactKind::Wall(k)),
            Contact::Obstacle(i) => self.groups.get(i).map(|g| ContactKind::Obstacle(g.kind)),
        }
    }

    /// The kind of the first thing the body touches ([`World::contact`]).
    pub fn contact_kind(&self, body: &Body) -> Option<ContactKind> {
        self.contact(body).and_then(|c| self.kind_of(c))
    }
}

#[cfg(test)]
mod body_tests {
    use super::*;
    use crate::scene::room::Room;

    fn room() -> Room {
        toml::from_str(
            r#"
size = [6.0, 10.0, 3.0]
lights = [{ at = [3.0, 5.0, 2.9], intensity = 2.0 }]
floor = { kind = "carpet", colour = [0.2, 0.2, 0.2] }
walls = { colours = [[0.8, 0.8, 0.8]] }
obstacles = [
  { kind = "box", at = [3.0, 5.0], size = [1.0, 1.0, 1.0], colour = [0.5, 0.1, 0.1] },
  { kind = "table", at = [1.5, 8.0], size = [1.0, 0.8, 0.75], colour = [0.5, 0.4, 0.1] },
]
"#,
        )
        .unwrap()
    }

    fn body(x: f64, y: f64, z: f64, yaw: f64) -> Body {
        Body {
            centre: [x, y, z],
            yaw_deg: yaw,
            half_side: 0.2585,
            half_height: 0.06,
        }
    }

    #[test]
    fn walls_and_boxes_are_touched_by_the_footprint() {
        let w = World::new(&room());
        assert_eq!(w.contact(&body(1.0, 1.0, 0.5, 0.0)), None);
        assert_eq!(w.contact(&body(0.2, 1.0, 0.5, 0.0)), Some(Contact::Wall(3)));
        assert_eq!(w.contact(&body(5.8, 1.0, 0.5, 0.0)), Some(Contact::Wall(1)));
        assert_eq!(w.contact(&body(3.0, 9.8, 0.5, 0.0)), Some(Contact::Wall(0)));
        // The box spans x 2.5..3.5: the footprint's edge at 2.5 - 0.25 misses, at 45 degrees its corner reaches.
        assert_eq!(w.contact(&body(2.24, 5.0, 0.5, 0.0)), None);
        assert_eq!(
            w.contact(&body(2.26, 5.0, 0.5, 0.0)),
            Some(Contact::Obstacle(0))
        );
        assert_eq!(
            w.contact(&body(2.2, 5.0, 0.5, 45.0)),
            Some(Contact::Obstacle(0))
        );
        assert_eq!(w.contact(&body(2.1, 5.0, 0.5, 45.0)), None);
        // Above the box.
        assert_eq!(w.contact(&body(3.0, 5.0, 1.2, 0.0)), None);
    }

    #[test]
    fn under_a_table_only_its_legs_and_top_count() {
        let w = World::new(&room());
        // Between the legs, below the top (0.71..0.75 m).
        assert_eq!(w.contact(&body(1.5, 8.0, 0.4, 0.0)), None);
        assert_eq!(
            w.contact(&body(1.5, 8.0, 0.7, 0.0)),
            Some(Contact::Obstacle(1))
        );
    }
}

#[cfg(test)]
mod cull_tests {
    use super::*;
    use crate::scene::room::{Rng, Room};

    fn uniform(rng: &mut Rng) -> f64 {
        (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn same(a: &Hit, b: &Hit) -> bool {
        a.t.to_bits() == b.t.to_bits()
            && a.point.map(f64::to_bits) == b.point.map(f64::to_bits)
            && a.normal.map(f64::to_bits) == b.normal.map(f64::to_bits)
            && a.surface == b.surface
    }

    /// Bundles of rays (narrow and wide, from eyes in the open, beside
    /// and inside obstacles) hit with the culled list what `cast` hits.
    #[test]
    fn culled_casts_match_full_casts_bit_for_bit() {
        let (mut culled, mut checked) = (0usize, 0usize);
        for seed in 1..=12 {
            let room = Room::from_seed(seed);
            let world = World::new(&room);
            let mut rng = Rng::new(seed ^ 0x5eed);
            let mut reach = Reach::default();
            for e in 0..24 {
                let eye = if e % 4 == 0 {
                    // Inside or at an obstacle's box.
                    let o = &room.obstacles[e / 4 % room.obstacles.len()];
                    [o.at[0], o.at[1], o.size[2] * uniform(&mut rng)]
                } else {
                    let mut p = [0.0; 3];
                    for (k, v) in p.iter_mut().enumerate() {
                        *v = 0.05 + (room.size[k] - 0.1) * uniform(&mut rng);
                    }
                    p
                };
                let view = world.view(eye);
                let centre = unit([
                    uniform(&mut rng) - 0.5,
                    uniform(&mut rng) - 0.5,
                    uniform(&mut rng) - 0.5,
                ]);
                let spread = [0.005, 0.05, 0.3][e % 3];
                let dirs: Vec<V3> = (0..64)
                    .map(|_| {
                        let j = [0, 1, 2].map(|_| spread * (uniform(&mut rng) - 0.5));
                        [centre[0] + j[0], centre[1] + j[1], centre[2] + j[2]]
                    })
                    .collect();
                world.reachable(&view, &dirs, &mut reach);
                let listed: u32 = reach.parts.iter().map(|p| p.1.count_ones()).sum();
                let total: usize = world.groups.iter().map(|g| g.parts.len()).sum();
                culled += total - listed as usize;
                for d in &dirs {
                    checked += 1;
                    assert!(
                        same(&world.cast(eye, *d), &world.cast_among(*d, &reach)),
                        "seed {seed}, eye {eye:?}, dir {d:?}"
                    );
                }
            }
        }
        // The culling did cull (the test compares something).
        assert!(
            culled > 100 && checked == 12 * 24 * 64,
            "{culled} parts culled"
        );
    }
}
