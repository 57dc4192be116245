//! The robot as spheres: per link, spheres fixed in one of the chain's frames, plus the link pairs
//! that self-collision checks (all pairs minus the SRDF's `disable_collisions`).

use mpao_robot::SerialChain;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::CheckError;

/// The Panda's fitted spheres (`tools/fit_panda_spheres.py`).
pub const PANDA_SPHERES_JSON: &str = include_str!("../assets/panda_spheres.json");
/// The Panda's SRDF (example-robot-data), for the self-collision pairs.
pub const PANDA_SRDF: &str = include_str!("../assets/panda_collision/panda.srdf");

/// Spheres of one link, in the frame of a chain link.
#[derive(Clone, Debug)]
pub struct SphereLink {
    /// Link name (as in the SRDF).
    pub name: String,
    /// Index into [`SerialChain::frames`] of the frame the spheres are expressed in.
    pub frame: usize,
    /// Centres (m) in that frame.
    pub centers: Vec<Vector3<f64>>,
    /// Radii (m).
    pub radii: Vec<f64>,
    /// One sphere enclosing all of this link's spheres (centre in the frame, radius).
    pub bound: (Vector3<f64>, f64),
    /// Whether the link may touch the articulated part (the fingers hold the handle).
    pub touches_part: bool,
    /// The moving joint whose frame carries the link (`None`: fixed to the base).
    pub joint: Option<usize>,
    /// Centres in that joint's frame (or the base frame), precomputed so placing a sphere costs
    /// one rotation and one translation.
    pub centers_in_joint: Vec<Vector3<f64>>,
    /// The bound's centre in that joint's frame.
    pub bound_in_joint: Vector3<f64>,
    /// A capsule (segment ends in the joint's frame, radius) around all the link's spheres:
    /// tighter than the bound for long links, used to skip self-collision pairs cheaply.
    pub capsule_in_joint: (Vector3<f64>, Vector3<f64>, f64),
}

/// The capsule around spheres: the segment through the two farthest-apart centres, spanning
/// every centre's projection, and the radius that covers every sphere.
fn enclosing_capsule(centers: &[Vector3<f64>], radii: &[f64]) -> (Vector3<f64>, Vector3<f64>, f64) {
    let (mut i0, mut i1, mut far) = (0, 0, 0.0);
    for i in 0..centers.len() {
        for j in i + 1..centers.len() {
            let d = (centers[i] - centers[j]).norm_squared();
            if d > far {
                (i0, i1, far) = (i, j, d);
            }
        }
    }
    let Some(dir) = (centers[i1] - centers[i0]).try_normalize(1e-12) else {
        let r = centers
            .iter()
            .zip(radii)
            .map(|(c, r)| (c - centers[0]).norm() + r)
            .fold(0.0, f64::max);
        return (centers[0], centers[0], r);
    };
    let t: Vec<f64> = centers
        .iter()
        .map(|c| (c - centers[i0]).dot(&dir))
        .collect();
    let (t0, t1) = (
        t.iter().cloned().fold(f64::INFINITY, f64::min),
        t.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
    );
    let (a, b) = (centers[i0] + dir * t0, centers[i0] + dir * t1);
    let r = centers
        .iter()
        .zip(radii)
        .map(|(c, r)| segment_distance(c, &a, &b) + r)
        .fold(0.0, f64::max);
    (a, b, r)
}

/// Distance from `p` to the segment `a`–`b`.
pub fn segment_distance(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(&ab) / ab.norm_squared().max(1e-24)).clamp(0.0, 1.0);
    (p - (a + ab * t)).norm()
}

/// A robot's sphere model bound to a chain.
#[derive(Clone, Debug)]
pub struct SphereModel {
    /// Links with spheres.
    pub links: Vec<SphereLink>,
    /// Pairs of link indices checked for self-collision.
    pub self_pairs: Vec<(usize, usize)>,
    /// Index of the link that sits on the base (checked against nothing it is mounted on).
    pub base_link: Option<usize>,
    /// The base column under the chain's root.
    pub base: crate::BaseBox,
}

/// A sphere file: `{"links":[…]}` (the fitting script's other fields are notes, not read).
#[derive(Deserialize)]
pub(crate) struct SphereFile {
    links: Vec<SphereFittedLink>,
}

/// A link of the fitting script's file: a [`SphereFileLink`] with the script's notes beside it.
#[derive(Deserialize)]
struct SphereFittedLink {
    link: String,
    frame: String,
    spheres: Vec<[f64; 4]>,
}

impl SphereFile {
    /// The links' spheres.
    pub(crate) fn links(self) -> Vec<SphereFileLink> {
        self.links
            .into_iter()
            .map(|l| SphereFileLink {
                link: l.link,
                frame: l.frame,
                spheres: l.spheres,
            })
            .collect()
    }
}

/// One link's spheres as files hold them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SphereFileLink {
    /// Link name.
    pub link: String,
    /// The chain frame the spheres are expressed in.
    pub frame: String,
    /// `[x, y, z, r]` per sphere (m).
    pub spheres: Vec<[f64; 4]>,
}

impl SphereModel {
    /// The built-in Panda model for a Panda chain (any tip at or beyond `panda_hand`).
    pub fn panda(chain: &SerialChain) -> Result<Self, CheckError> {
        Self::from_json(
            chain,
            PANDA_SPHERES_JSON,
            PANDA_SRDF,
            &["panda_leftfinger", "panda_rightfinger"],
        )
    }

    /// A model from a sphere JSON (`{"links":[{"link","frame","spheres":[[x,y,z,r],…]}]}`) and an SRDF;
    /// `grasping` names the links allowed to touch the articulated part.
    pub fn from_json(
        chain: &SerialChain,
        json: &str,
        srdf: &str,
        grasping: &[&str],
    ) -> Result<Self, CheckError> {
        let file: SphereFile = serde_json::from_str(json).map_err(CheckError::SphereFile)?;
        let file_links = file.links();
        let disabled = disabled_pairs(srdf);
        let mut pairs = Vec::new();
        for (i, a) in file_links.iter().enumerate() {
            for b in &file_links[i + 1..] {
                let (a, b) = (a.link.as_str(), b.link.as_str());
                if !disabled
                    .iter()
                    .any(|(x, y)| (x == a && y == b) || (x == b && y == a))
                {
                    pairs.push((a, b));
                }
            }
        }
        Self::from_links(chain, &file_links, &pairs, grasping)
    }

    /// A model from per-link spheres, checking the link pairs `pairs` for self-collision;
    /// `grasping` names the links allowed to touch the articulated part.
    pub fn from_links(
        chain: &SerialChain,
        file_links: &[SphereFileLink],
        pairs: &[(&str, &str)],
        grasping: &[&str],
    ) -> Result<Self, CheckError> {
        let mut links = Vec::new();
        for l in file_links.iter().cloned() {
            let frame = chain.frame_index(&l.frame).ok_or_else(|| {
                CheckError::SphereModel(format!(
                    "link {} uses frame {} which is not on the chain {} → {}",
                    l.link, l.frame, chain.base_link, chain.tip_link
                ))
            })?;
            if links.iter().any(|x: &SphereLink| x.name == l.link) {
                return Err(CheckError::SphereModel(format!(
                    "link {} has two sphere lists",
                    l.link
                )));
            }
            if l.spheres.is_empty()
                || l.spheres.iter().flatten().any(|v| !v.is_finite())
                || l.spheres.iter().any(|s| s[3] <= 0.0)
            {
                return Err(CheckError::SphereModel(format!(
                    "link {}: spheres must be finite with positive radii",
                    l.link
                )));
            }
            let centers: Vec<Vector3<f64>> = l
                .spheres
                .iter()
                .map(|s| Vector3::new(s[0], s[1], s[2]))
                .collect();
            let radii: Vec<f64> = l.spheres.iter().map(|s| s[3]).collect();
            let mid = centers.iter().sum::<Vector3<f64>>() / centers.len() as f64;
            let reach = centers
                .iter()
                .zip(&radii)
                .map(|(c, r)| (c - mid).norm() + r)
                .fold(0.0, f64::max);
            let placement = &chain.frames()[frame];
            let to_joint = |c: &Vector3<f64>| {
                placement
                    .joint_from_frame
                    .transform_point(&(*c).into())
                    .coords
            };
            links.push(SphereLink {
                touches_part: grasping.contains(&l.link.as_str()),
                name: l.link,
                frame,
                joint: placement.after_joint,
                centers_in_joint: centers.iter().map(to_joint).collect(),
                bound_in_joint: to_joint(&mid),
                capsule_in_joint: {
                    let in_joint: Vec<Vector3<f64>> = centers.iter().map(to_joint).collect();
                    enclosing_capsule(&in_joint, &radii)
                },
                centers,
                radii,
                bound: (mid, reach),
            });
        }
        let index = |name: &str| {
            links
                .iter()
                .position(|l: &SphereLink| l.name == name)
                .ok_or_else(|| {
                    CheckError::SphereModel(format!(
                        "self-collision pair names {name}, which has no spheres"
                    ))
                })
        };
        let mut self_pairs = Vec::new();
        for (a, b) in pairs {
            let (i, j) = (index(a)?, index(b)?);
            if i == j {
                return Err(CheckError::SphereModel(format!(
                    "self-collision pair {a}–{a} names one link twice"
                )));
            }
            self_pairs.push((i.min(j), i.max(j)));
        }
        self_pairs.sort_unstable();
        self_pairs.dedup();
        let base_link = links.iter().position(|l| l.frame == 0);
        Ok(Self {
            links,
            self_pairs,
            base_link,
            base: crate::BaseBox::default(),
        })
    }

    /// Total number of spheres.
    pub fn sphere_count(&self) -> usize {
        self.links.iter().map(|l| l.radii.len()).sum()
    }
}

/// `(link1, link2)` of every `<disable_collisions …/>` in an SRDF.
pub fn disabled_pairs(srdf: &str) -> Vec<(String, String)> {
    let attr = |tag: &str, name: &str| -> Option<String> {
        let key = format!("{name}=\"");
        let start = tag.find(&key)? + key.len();
        Some(tag[start..].split('"').next()?.to_string())
    };
    srdf.split("<disable_collisions")
        .skip(1)
        .filter_map(|rest| {
            let tag = rest.split('>').next()?;
            Some((attr(tag, "link1")?, attr(tag, "link2")?))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn panda_model_binds_to_the_tcp_chain_with_the_srdf_pairs() {
        let chain = mpao_robot::panda::chain(mpao_robot::panda::TCP_LINK).unwrap();
        let model = SphereModel::panda(&chain).unwrap();
        assert_eq!(model.links.len(), 11);
        // 11 bodies give 55 pairs; the SRDF disables 35 of them.
        assert_eq!(disabled_pairs(PANDA_SRDF).len(), 35);
        assert_eq!(model.self_pairs.len(), 20);
        assert!(model.links.iter().filter(|l| l.touches_part).count() == 2);
        assert_eq!(
            model.base_link.map(|i| model.links[i].name.as_str()),
            Some("panda_link0")
        );
    }
}
