//! A robot directory made from a robot's own files (`mpao robot import`): the URDF's chain, spheres
//! fitted to each link's collision geometry with their coverage measured, the self-collision
//! pairs (the SRDF's, or found by sampling), the grasp links, base footprint and mount heights.

use std::path::{Path, PathBuf};

use mpao_robot::SerialChain;

use mpao_check::robot::{
    chain_reach, read_bounded_text, FitReport, Robot, RobotFile, RobotFileError, SkippedPair,
    ROBOT_FORMAT,
};
use mpao_check::sphere_model::{disabled_pairs, SphereFileLink};
use mpao_check::SphereModel;

use crate::error::ImportError;
use crate::{fit, geometry, pairs};

/// What `mpao robot import` is asked for.
#[derive(Clone, Debug)]
pub struct ImportSettings {
    /// The grasp frame link (the chain's tip).
    pub tip: String,
    /// The chain's root (default: the URDF's root link).
    pub root: Option<String>,
    /// The robot's name (default: the URDF's).
    pub name: Option<String>,
    /// An SRDF whose `disable_collisions` decide the self-collision pairs, less those the spheres
    /// make always touch (default: sampling alone).
    pub srdf: Option<PathBuf>,
    /// Links allowed to touch the part (default: the tip, or its nearest ancestor with collision
    /// geometry, and the links hanging off it).
    pub grasp_links: Option<Vec<String>>,
    /// The base column's footprint (m).
    pub base_footprint: [f64; 2],
    /// Θ's four mount heights (m).
    pub mount_heights: [f64; 4],
    /// Surface points per link the spheres are fitted to.
    pub points_per_link: usize,
    /// Random configurations sampled to find the self-collision pairs.
    pub pair_samples: usize,
}

impl Default for ImportSettings {
    fn default() -> Self {
        Self {
            tip: String::new(),
            root: None,
            name: None,
            srdf: None,
            grasp_links: None,
            base_footprint: [0.6, 0.6],
            mount_heights: mpao_check::base::PAPER_MOUNT_HEIGHTS,
            points_per_link: 2000,
            pair_samples: 5000,
        }
    }
}

/// The link pairs (indices into a sphere model's links) checked, and those skipped with why.
type PairSplit = (Vec<(usize, usize)>, Vec<SkippedPair>);

/// Imports the robot of `urdf_path` with `settings`.
pub fn import_robot(urdf_path: &Path, settings: &ImportSettings) -> Result<Robot, ImportError> {
    let urdf_error = |e: Box<dyn std::error::Error + Send + Sync>| ImportError::Urdf {
        path: urdf_path.to_path_buf(),
        source: e,
    };
    mpao_check::robot::check_base(
        settings.base_footprint,
        settings.mount_heights,
        &urdf_path.with_file_name(mpao_check::robot::ROBOT_FILE),
    )
    .map_err(|e| ImportError::Description(Box::new(e)))?;
    let text = read_bounded_text(urdf_path).map_err(|e| urdf_error(e.into()))?;
    let robot = urdf_rs::read_from_string(&text).map_err(|e| urdf_error(e.into()))?;
    let chain = SerialChain::from_urdf_str(&text, settings.root.as_deref(), &settings.tip)
        .map_err(|source| ImportError::Chain {
            path: urdf_path.to_path_buf(),
            source: Box::new(source),
        })?;
    let mut notes = geometry::GeometryNotes::default();
    let links = geometry::link_geometry(&robot, &chain, urdf_path, &mut notes)?;
    if links.is_empty() {
        return Err(ImportError::Geometry {
            link: chain.tip_link.clone(),
            reason: format!(
                "no link of the chain {} → {} has collision geometry: there is nothing to check",
                chain.base_link, chain.tip_link
            ),
        });
    }
    let (sphere_links, fit) = fit_links(&links, settings.points_per_link);
    let grasp_links = match &settings.grasp_links {
        Some(g) => g.clone(),
        None => default_grasp_links(&robot, &chain, &sphere_links),
    };
    let every = every_pair_model(&chain, &sphere_links, &grasp_links)?;
    let (checked, skipped) = self_collision_pairs(&chain, &every, settings, &mut notes)?;
    let pair_names =
        |&(a, b): &(usize, usize)| [every.links[a].name.clone(), every.links[b].name.clone()];
    let file = RobotFile {
        format: ROBOT_FORMAT.into(),
        name: settings.name.clone().unwrap_or_else(|| robot.name.clone()),
        root: chain.base_link.clone(),
        tip: chain.tip_link.clone(),
        grasp_links,
        base_footprint_m: settings.base_footprint,
        mount_heights_m: settings.mount_heights,
        reach_m: chain_reach(&chain),
        spheres: sphere_links,
        self_collision_pairs: checked.iter().map(pair_names).collect(),
        skipped_pairs: skipped,
        fit: Some(fit),
        notes: notes.notes,
        finger_stroke_m: None,
    };
    Robot::from_parts(
        file,
        text,
        &urdf_path.with_file_name(mpao_check::robot::ROBOT_FILE),
    )
    .map_err(|e| ImportError::Description(Box::new(e)))
}

/// The sphere model of `sphere_links` that checks every pair of links (the grasp links
/// `grasp_links` allowed to touch the part).
fn every_pair_model(
    chain: &SerialChain,
    sphere_links: &[SphereFileLink],
    grasp_links: &[String],
) -> Result<SphereModel, ImportError> {
    let names: Vec<&str> = sphere_links.iter().map(|l| l.link.as_str()).collect();
    let mut all_pairs = Vec::new();
    for (i, a) in names.iter().enumerate() {
        for b in &names[i + 1..] {
            all_pairs.push((*a, *b));
        }
    }
    let grasping: Vec<&str> = grasp_links.iter().map(String::as_str).collect();
    SphereModel::from_links(chain, sphere_links, &all_pairs, &grasping).map_err(|e| {
        ImportError::Geometry {
            link: chain.tip_link.clone(),
            reason: e.to_string(),
        }
    })
}

/// The self-collision pairs of `every`'s links to check and those skipped: the SRDF's less those
/// sampling finds always touching or neighbours, or sampling's alone; notes how in `notes`.
fn self_collision_pairs(
    chain: &SerialChain,
    every: &SphereModel,
    settings: &ImportSettings,
    notes: &mut geometry::GeometryNotes,
) -> Result<PairSplit, ImportError> {
    Ok(match &settings.srdf {
        Some(srdf_path) => {
            // The SRDF's pairs assume the exact meshes: a pair the spheres make touch in nearly
            // every configuration (or neighbours) cannot be checked with spheres, so sampling
            // still removes those.
            let (srdf_checked, mut skipped) = srdf_pairs(srdf_path, every)?;
            let (_, sampled_skips) = pairs::sampled_pairs(chain, every, settings.pair_samples, 0);
            let mut checked = Vec::new();
            for (a, b) in srdf_checked {
                let names = [every.links[a].name.clone(), every.links[b].name.clone()];
                match sampled_skips
                    .iter()
                    .find(|p| p.links == names && p.reason != "never")
                {
                    Some(p) => skipped.push(p.clone()),
                    None => checked.push((a, b)),
                }
            }
            notes.notes.push(format!(
                "self-collision pairs from {}, less those the spheres make always touch or that are neighbours ({} configurations sampled)",
                srdf_path.file_name().unwrap_or_default().to_string_lossy(),
                settings.pair_samples
            ));
            (checked, skipped)
        }
        None => {
            let (checked, skipped) = pairs::sampled_pairs(chain, every, settings.pair_samples, 0);
            notes.notes.push(format!(
                "self-collision pairs found by sampling {} configurations",
                settings.pair_samples
            ));
            (checked, skipped)
        }
    })
}

/// Spheres per link and the fit's coverage over all links.
fn fit_links(links: &[geometry::LinkGeometry], points: usize) -> (Vec<SphereFileLink>, FitReport) {
    let mut report = FitReport {
        points_per_link: points,
        coverage_error_m: 0.0,
        max_overreach_m: 0.0,
    };
    let mut out = Vec::new();
    for (k, l) in links.iter().enumerate() {
        let spheres = fit::fit_spheres(&fit::surface_points(&l.triangles, points, k as u64));
        // Measured on another, four times denser sample than the fit saw.
        let check = fit::surface_points(&l.triangles, 4 * points, 1_000_003 + k as u64);
        let (outside, overreach) = fit::coverage(&check, &spheres);
        report.coverage_error_m = report.coverage_error_m.max(outside);
        report.max_overreach_m = report.max_overreach_m.max(overreach);
        out.push(SphereFileLink {
            link: l.link.clone(),
            frame: l.frame.clone(),
            spheres,
        });
    }
    (out, report)
}

/// The SRDF's pairs: every pair but its `disable_collisions`.
fn srdf_pairs(path: &Path, every: &SphereModel) -> Result<PairSplit, ImportError> {
    let srdf_error = |source| ImportError::Srdf {
        path: path.to_path_buf(),
        source: Box::new(source),
    };
    let text = read_bounded_text(path).map_err(srdf_error)?;
    if !text.contains("<robot") {
        return Err(srdf_error(RobotFileError::Invalid {
            path: path.to_path_buf(),
            reason: "no <robot> element: an SRDF is XML with <disable_collisions link1=… link2=…/> in a <robot>".into(),
        }));
    }
    let disabled = disabled_pairs(&text);
    let (mut checked, mut skipped) = (Vec::new(), Vec::new());
    for &(a, b) in &every.self_pairs {
        let (x, y) = (&every.links[a].name, &every.links[b].name);
        if disabled
            .iter()
            .any(|(p, q)| (p == x && q == y) || (p == y && q == x))
        {
            skipped.push(SkippedPair {
                links: [x.clone(), y.clone()],
                reason: "srdf".into(),
            });
        } else {
            checked.push((a, b));
        }
    }
    Ok((checked, skipped))
}

/// The tip, or its nearest ancestor with spheres, and the links with spheres that hang off it
/// outside the chain (fingers).
fn default_grasp_links(
    robot: &urdf_rs::Robot,
    chain: &SerialChain,
    links: &[SphereFileLink],
) -> Vec<String> {
    let has = |name: &str| links.iter().any(|l| l.link == name);
    let parent = |name: &str| {
        robot
            .joints
            .iter()
            .find(|j| j.child.link == name)
            .map(|j| j.parent.link.clone())
    };
    // Up the chain's own frames only: above its root the URDF may be anything.
    let mut hand = chain.tip_link.clone();
    while !has(&hand) {
        match parent(&hand) {
            Some(p) if hand != chain.base_link => hand = p,
            _ => return Vec::new(),
        }
    }
    let mut out = vec![hand.clone()];
    for l in links
        .iter()
        .filter(|l| chain.frame_index(&l.link).is_none())
    {
        let mut up = parent(&l.link);
        for _ in 0..=robot.joints.len() {
            let Some(p) = up else { break };
            if p == hand {
                out.push(l.link.clone());
                break;
            }
            if chain.frame_index(&p).is_some() {
                break;
            }
            up = parent(&p);
        }
    }
    out
}
