//! Random model files for the tests (unit tests here and the integration
//! tests under tests/): not part of the API, hidden from its documentation.

use super::format::{FeatureSpec, ModelFile, Node, Provenance, FORMAT, POSITION_RANGE, VERSION};

/// A random model over `spec` (for tests: every feature kind, thresholds
/// at the ends of their ranges and between, leaves of both signs).
pub fn random_file(spec: FeatureSpec, trees: usize, seed: u64) -> ModelFile {
    let mut s = seed;
    let mut next = move |m: u64| {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 17) % m.max(1)
    };
    let p = spec.planes.len() as u64;
    let trees = (0..trees)
        .map(|_| {
            let mut nodes = vec![Node::Leaf { v: 0 }];
            let mut open = vec![(0usize, 0u32)];
            while let Some((at, depth)) = open.pop() {
                if depth >= 6 || next(4) == 0 {
                    nodes[at] = Node::Leaf {
                        v: next(4001) as i64 - 2000,
                    };
                    continue;
                }
                let f = next(2 * p + 1) as u32;
                let t = match f as u64 {
                    f if f < p => [0, 1, u32::MAX as i64, next(64) as i64, next(2000) as i64]
                        [next(5) as usize],
                    f if f < 2 * p => [
                        i32::MIN as i64,
                        i32::MAX as i64,
                        next(64) as i64 - 32,
                        next(400) as i64 - 200,
                    ][next(4) as usize],
                    _ => [0, POSITION_RANGE, next(1025) as i64][next(3) as usize],
                };
                let l = nodes.len();
                nodes[at] = Node::Split {
                    f,
                    t,
                    l: l as u32,
                    r: l as u32 + 1,
                };
                nodes.extend([Node::Leaf { v: 0 }, Node::Leaf { v: 0 }]);
                open.push((l, depth + 1));
                open.push((l + 1, depth + 1));
            }
            nodes
        })
        .collect();
    ModelFile {
        format: FORMAT.into(),
        version: VERSION,
        kind: "boosted".into(),
        features: spec,
        scale: 1024,
        bias: next(201) as i64 - 100,
        threshold: next(101) as i64 - 50,
        trees,
        provenance: Provenance::default(),
    }
}

/// A two-feature spec at the default parameters (the unit tests' own).
#[cfg(test)]
pub(crate) fn two_feature_spec() -> FeatureSpec {
    FeatureSpec::of(
        &crate::params::Params::default(),
        vec!["a".into(), "b".into()],
    )
}

/// A model file through its JSON text and `Model::parse`, as a load does;
/// the error as its message.
#[cfg(test)]
pub(crate) fn through_json(file: &ModelFile) -> Result<super::Model, String> {
    let text = serde_json::to_string(file).expect("a model file serialises");
    super::Model::parse(&text, std::path::Path::new("m.json")).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;

    #[test]
    fn random_files_are_valid_and_differ_by_seed() {
        let spec = FeatureSpec::of(&Params::default(), vec!["a".into()]);
        let a = random_file(spec.clone(), 3, 1);
        assert_eq!(a.trees.len(), 3);
        a.validate().unwrap();
        assert_eq!(a, random_file(spec.clone(), 3, 1));
        assert_ne!(a, random_file(spec, 3, 2));
    }
}
