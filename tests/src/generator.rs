//! Seeded random bond graphs as `.bg` text: junction trees of 0- and 1-junctions
//! joined by bonds, TFs, GYs or a two-port capsule, with I, C, R, Se, Sf and a
//! one-port capsule hung on the junctions.
//!
//! Every generated model is well formed (every port bonded once, names unique,
//! parameters positive), so the front end accepts it; causality may still reject it
//! (two flow sources on a 1-junction, …), which is a legitimate diagnostic. Each model
//! has one output, `energy`: the stored energy Σ p²/2m + Σ k q²/2 of every I and C
//! (capsules report their own share), so a passive model's column must never grow.
//!
//! The generator reads its choices from a [`Draw`]: a seed for property tests, or a
//! fuzzer's bytes (each byte one choice, so mutations change structure locally).
//! It depends on nothing but `std`, so the fuzz crate includes this file directly.

use std::fmt::Write as _;

/// The source of every random choice: the given bytes first, then a splitmix64
/// stream seeded from them (so any input, even empty, yields a whole model).
#[derive(Clone, Debug)]
pub struct Draw {
    bytes: Vec<u8>,
    pos: usize,
    state: u64,
}

impl Draw {
    pub fn from_seed(seed: u64) -> Draw {
        Draw {
            bytes: Vec::new(),
            pos: 0,
            state: seed,
        }
    }

    /// Choices from `bytes`, then from a stream seeded by their FNV-1a hash.
    pub fn from_bytes(bytes: &[u8]) -> Draw {
        let hash = bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
            (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
        });
        Draw {
            bytes: bytes.to_vec(),
            pos: 0,
            state: hash,
        }
    }

    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn next_byte(&mut self) -> u8 {
        match self.bytes.get(self.pos) {
            Some(&b) => {
                self.pos += 1;
                b
            }
            None => (self.next_u64() >> 56) as u8,
        }
    }

    /// A number in `0..n` (`n` ≥ 1).
    pub fn below(&mut self, n: usize) -> usize {
        usize::from(self.next_byte()) % n.max(1)
    }

    /// True with probability about `percent` / 100.
    pub fn chance(&mut self, percent: usize) -> bool {
        self.below(100) < percent
    }

    /// A value in `[lo, hi]`, rounded to three decimals (short, exact-looking text).
    pub fn value(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = f64::from(self.next_byte()) / 255.0;
        ((lo + (hi - lo) * unit) * 1000.0).round() / 1000.0
    }
}

/// What kind of model to generate.
#[derive(Clone, Copy, Debug)]
pub struct Shape {
    /// No energy enters after t = 0: sources are absent or impose zero.
    pub passive: bool,
    /// Junctions in the tree (at least 1).
    pub max_junctions: usize,
    /// May use the `Cell` (one-port) and `Link` (two-port) capsules.
    pub capsules: bool,
}

/// A generated model and what the generator knows about it.
#[derive(Clone, Debug)]
pub struct Generated {
    pub text: String,
    pub passive: bool,
    /// Number of I and C elements, capsule insides included (states, unless some
    /// end up in differential causality).
    pub storages: usize,
}

/// A one-port capsule: mass, spring and damper on one 1-junction; and a two-port one:
/// a series spring between two junctions. Each reports its stored energy.
const CAPSULES: &str = "\
/// A damped oscillator cell bonded by its single port.
capsule Cell {
    port a;
    param m = 1; param k = 1; param r = 0.5; param p0 = 0; param q0 = 0;
    1 j;
    I mass (m = m, p0 = p0);
    C spring (k = k, q0 = q0);
    R damper (r = r);
    a -> j; j -> mass; j -> spring; j -> damper;
    output energy = mass.p^2/(2*m) + k*spring.q^2/2;
}

/// A series spring: power enters at `a` and leaves at `b`.
capsule Link {
    port a, b;
    param k = 1; param q0 = 0;
    0 n;
    C spring (k = k, q0 = q0);
    a -> n -> b;
    n -> spring;
    output energy = k*spring.q^2/2;
}

";

struct Builder<'a> {
    draw: &'a mut Draw,
    shape: Shape,
    body: String,
    energy: Vec<String>,
    storages: usize,
    uses_capsules: bool,
    next_id: usize,
}

impl Builder<'_> {
    fn name(&mut self, prefix: &str) -> String {
        self.next_id += 1;
        format!("{prefix}{}", self.next_id)
    }

    fn line(&mut self, text: &str) {
        let _ = writeln!(self.body, "    {text}");
    }

    /// Hang one element on junction `j`.
    fn element(&mut self, j: &str) {
        let kinds = if self.shape.capsules { 5 } else { 4 };
        match self.draw.below(kinds) {
            0 => {
                let (name, m, p0) = (
                    self.name("m"),
                    self.draw.value(0.5, 2.0),
                    self.draw.value(-1.0, 1.0),
                );
                self.line(&format!("I {name} (m = {m}, p0 = {p0}); {j} -> {name};"));
                self.energy.push(format!("{name}.p^2/(2*{m})"));
                self.storages += 1;
            }
            1 => {
                let (name, k, q0) = (
                    self.name("k"),
                    self.draw.value(0.5, 4.0),
                    self.draw.value(-1.0, 1.0),
                );
                self.line(&format!("C {name} (k = {k}, q0 = {q0}); {j} -> {name};"));
                self.energy.push(format!("{k}*{name}.q^2/2"));
                self.storages += 1;
            }
            2 => {
                let (name, r) = (self.name("r"), self.draw.value(0.1, 2.0));
                self.line(&format!("R {name} (r = {r}); {j} -> {name};"));
            }
            3 => self.source(j),
            _ => {
                let name = self.name("cell");
                let (m, k, r) = (
                    self.draw.value(0.5, 2.0),
                    self.draw.value(0.5, 4.0),
                    self.draw.value(0.1, 2.0),
                );
                let (p0, q0) = (self.draw.value(-1.0, 1.0), self.draw.value(-1.0, 1.0));
                self.line(&format!(
                    "Cell {name} (m = {m}, k = {k}, r = {r}, p0 = {p0}, q0 = {q0}); {j} -> {name};"
                ));
                self.energy.push(format!("{name}.energy"));
                self.storages += 2;
                self.uses_capsules = true;
            }
        }
    }

    /// An Se or Sf into `j`: zero when passive, else a constant or a sine.
    fn source(&mut self, j: &str) {
        let effort = self.draw.chance(50);
        let name = self.name(if effort { "se" } else { "sf" });
        let value = if self.shape.passive {
            "0".to_string()
        } else if self.draw.chance(50) {
            format!("{}", self.draw.value(-2.0, 2.0))
        } else {
            format!(
                "{}*sin({}*t)",
                self.draw.value(-2.0, 2.0),
                self.draw.value(0.5, 5.0)
            )
        };
        let (kind, arg) = if effort { ("Se", "e") } else { ("Sf", "f") };
        self.line(&format!("{kind} {name} ({arg} = {value}); {name} -> {j};"));
    }

    /// Join the new junction `child` to `parent`.
    fn edge(&mut self, parent: &str, child: &str) {
        let kinds = if self.shape.capsules { 4 } else { 3 };
        match self.draw.below(kinds) {
            0 => {
                if self.draw.chance(50) {
                    self.line(&format!("{parent} -> {child};"));
                } else {
                    self.line(&format!("{child} -> {parent};"));
                }
            }
            1 => {
                let (name, n) = (self.name("tf"), self.draw.value(0.5, 2.0));
                self.line(&format!(
                    "TF {name} (n = {n}); {parent} -> {name} -> {child};"
                ));
            }
            2 => {
                let (name, r) = (self.name("gy"), self.draw.value(0.5, 2.0));
                self.line(&format!(
                    "GY {name} (r = {r}); {parent} -> {name} -> {child};"
                ));
            }
            _ => {
                let (name, k, q0) = (
                    self.name("link"),
                    self.draw.value(0.5, 4.0),
                    self.draw.value(-1.0, 1.0),
                );
                self.line(&format!(
                    "Link {name} (k = {k}, q0 = {q0}); {parent} -> {name}.a; {name}.b -> {child};"
                ));
                self.energy.push(format!("{name}.energy"));
                self.storages += 1;
                self.uses_capsules = true;
            }
        }
    }
}

/// One random model of the given shape.
pub fn model(draw: &mut Draw, shape: Shape) -> Generated {
    let n = 1 + draw.below(shape.max_junctions.max(1));
    let mut b = Builder {
        draw,
        shape,
        body: String::new(),
        energy: Vec::new(),
        storages: 0,
        uses_capsules: false,
        next_id: 0,
    };
    let mut junctions: Vec<String> = Vec::with_capacity(n);
    let mut has_children = vec![false; n];
    for i in 0..n {
        let kind = if b.draw.chance(50) { "0" } else { "1" };
        let name = format!("j{i}");
        b.line(&format!("{kind} {name};"));
        if i > 0 {
            let parent = b.draw.below(i);
            has_children[parent] = true;
            let parent_name = junctions[parent].clone();
            b.edge(&parent_name, &name);
        }
        junctions.push(name);
    }
    for (i, j) in junctions.iter().enumerate() {
        // Leaves and a lone root get at least one element, so no junction dangles.
        let least = usize::from(i == 0 && n == 1 || !has_children[i]);
        let count = least.max(b.draw.below(4));
        for _ in 0..count {
            b.element(j);
        }
    }
    let energy = if b.energy.is_empty() {
        "0".to_string()
    } else {
        b.energy.join(" + ")
    };
    let mut text = String::new();
    if b.uses_capsules {
        text.push_str(CAPSULES);
    }
    text.push_str("model Generated {\n");
    text.push_str(&b.body);
    let _ = writeln!(text, "    output energy = {energy};");
    text.push_str("}\n");
    Generated {
        text,
        passive: shape.passive,
        storages: b.storages,
    }
}
