//! The candidate set Θ (paper §IV-B): 704 base positions (an 11 × 16 grid at 10 cm over 1 m × 1.5 m in
//! the object's frame, at 4 mount heights) × 10 arm configurations = 7040 strategies θ0.
//!
//! The object's frame: origin on the floor under the handle (moved back by half the grasp's
//! retreat for parts whose grasp moves away from the robot, see [`grid_origin`]); x horizontal,
//! out of the face (the face
//! normal projected on the floor; for a horizontal face such as a toilet lid, its `up` direction,
//! from the hinge toward the tip); y = z × x, to the left of someone facing the face. Grid row `r`
//! (0…10) stands `0.3 + 0.1 r` m out along x, column `c` (0…15) at `−0.75 + 0.1 c` m along y;
//! the base faces the handle. Index `((arm · 4 + height) · 11 + row) · 16 + col` matches the
//! ranking's 40 × 11 × 16 output (channel = arm · 4 + height).

use mpao_check::{Candidate, Robot, RobotIdentity};
use mpao_robot::SerialChain;
use mpao_world::ArticulatedObject;
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::error::DatasetError;

/// Grid rows (out from the face).
pub const ROWS: usize = 11;
/// Grid columns (across the face).
pub const COLS: usize = 16;
/// Grid spacing (m).
pub const SPACING: f64 = 0.1;
/// Distance of row 0 from the handle along the face normal (m).
pub const FIRST_ROW: f64 = 0.3;
/// Mount heights (m), the paper's four.
pub const HEIGHTS: [f64; 4] = [0.25, 0.5, 1.0, 1.5];
/// Arm configurations kept.
pub const ARMS: usize = 10;
/// Candidates in Θ.
pub const SIZE: usize = ARMS * HEIGHTS.len() * ROWS * COLS;

/// The candidate set: the arm configurations, the mount heights and the robot they are for
/// (the grid is fixed).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThetaSet {
    /// The `ARMS` arm configurations θ0, in index order.
    pub arms: Vec<Vec<f64>>,
    /// How they were chosen (for the record).
    pub provenance: String,
    /// The four mount heights (m; absent in files: the paper's [`HEIGHTS`]).
    #[serde(default = "paper_heights", skip_serializing_if = "is_paper_heights")]
    pub heights: [f64; 4],
    /// The robot the arm configurations are for (absent: the built-in Panda).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<RobotIdentity>,
}

fn paper_heights() -> [f64; 4] {
    HEIGHTS
}

fn is_paper_heights(h: &[f64; 4]) -> bool {
    *h == HEIGHTS
}

impl Default for ThetaSet {
    /// No arm configurations yet, the paper's heights, the built-in Panda.
    fn default() -> Self {
        Self {
            arms: Vec::new(),
            provenance: String::new(),
            heights: HEIGHTS,
            robot: None,
        }
    }
}

/// Decoded parts of a candidate index.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ThetaIndex {
    /// Arm configuration 0…9.
    pub arm: usize,
    /// Height 0…3 (index into [`HEIGHTS`]).
    pub height: usize,
    /// Grid row 0…10.
    pub row: usize,
    /// Grid column 0…15.
    pub col: usize,
}

impl ThetaIndex {
    /// From a flat index in `0..SIZE`.
    pub fn from_flat(i: usize) -> Self {
        Self {
            col: i % COLS,
            row: (i / COLS) % ROWS,
            height: (i / (COLS * ROWS)) % HEIGHTS.len(),
            arm: i / (COLS * ROWS * HEIGHTS.len()),
        }
    }

    /// The flat index.
    pub fn flat(&self) -> usize {
        ((self.arm * HEIGHTS.len() + self.height) * ROWS + self.row) * COLS + self.col
    }
}

/// The origin of the object's frame on the floor: under the handle, moved back by half of how
/// far the grasp retreats from the robot's side over the motion (a toilet lid's tip rises back
/// over its hinge; handles of drawers and doors only come toward the robot, so they stay put).
pub fn grid_origin(object: &ArticulatedObject) -> Vector3<f64> {
    let out = object.outward();
    let h = object.handle.position;
    let retreat = object
        .waypoints(10)
        .iter()
        .map(|w| (w.translation.vector - h).dot(&out))
        .fold(0.0, f64::min);
    let origin = h + out * (retreat / 2.0);
    Vector3::new(origin.x, origin.y, 0.0)
}

/// The scene position (x, y) of grid cell (`row`, `col`) for `object`.
pub fn grid_position(object: &ArticulatedObject, row: usize, col: usize) -> (f64, f64) {
    grid_position_at(object, row as f64, col as f64)
}

/// The scene position (x, y) at fractional grid coordinates (`row`, `col`) for `object`: between
/// the cells of [`grid_position`] (a finer grid of base placements).
pub fn grid_position_at(object: &ArticulatedObject, row: f64, col: f64) -> (f64, f64) {
    let x_axis = object.outward();
    let y_axis = Vector3::z().cross(&x_axis);
    let h = grid_origin(object);
    let p = Vector3::new(h.x, h.y, 0.0)
        + x_axis * (FIRST_ROW + SPACING * row)
        + y_axis * (-0.75 + SPACING * col);
    (p.x, p.y)
}

impl ThetaSet {
    /// Reads and checks a Θ file (`theta.json`, from `mpao theta select`): [`ARMS`] arm
    /// configurations of `dof` finite joint values each.
    pub fn read(path: &std::path::Path, dof: usize) -> Result<Self, DatasetError> {
        let text = std::fs::read_to_string(path).map_err(|e| crate::error::io(path, e))?;
        Self::parse(&text, path, dof)
    }

    /// Parses and checks the text of a Θ file; `path` names it in errors.
    pub fn parse(text: &str, path: &std::path::Path, dof: usize) -> Result<Self, DatasetError> {
        let bad = |reason: String| crate::error::format(path, reason);
        let theta: Self = serde_json::from_str(text)
            .map_err(|e| crate::error::caused(path, "not a Θ file", e))?;
        if theta.arms.len() != ARMS
            || theta
                .arms
                .iter()
                .any(|a| a.len() != dof || a.iter().any(|v| !v.is_finite()))
        {
            return Err(bad(format!(
                "field `arms`: expected {ARMS} finite {dof}-joint configurations"
            )));
        }
        let h = theta.heights;
        if h.iter().any(|v| !(0.0..=3.0).contains(v)) || h.windows(2).any(|p| p[0] >= p[1]) {
            return Err(bad(format!(
                "field `heights`: {h:?}: expected four increasing heights between 0 and 3 m"
            )));
        }
        Ok(theta)
    }

    /// Writes this Θ as `path` (pretty JSON, atomically).
    pub fn write(&self, path: &std::path::Path) -> Result<(), DatasetError> {
        let json = serde_json::to_string_pretty(self)
            .map_err(|e| crate::error::caused(path, "cannot serialise Θ", e))?;
        mpao_world::io::write_atomic(path, json.as_bytes())
            .map_err(|e| crate::error::caused(path, "cannot write", e))
    }

    /// The hash that identifies this Θ in label manifests and model files: over the arm
    /// configurations, the grid, the heights and the robot (the provenance is a note).
    pub fn hash(&self) -> String {
        let arms = serde_json::to_string(&self.arms).unwrap_or_default();
        let grid = format!("{ROWS}x{COLS}@{SPACING}+{FIRST_ROW};{:?}", self.heights);
        let robot = self
            .robot
            .as_ref()
            .map_or(String::new(), |r| r.hash.clone());
        crate::hash::fnv1a64([grid.as_bytes(), arms.as_bytes(), robot.as_bytes()])
    }

    /// Refuses this Θ (read from `path`) when it was made for another robot than `robot`.
    pub fn check_robot(&self, path: &std::path::Path, robot: &Robot) -> Result<(), DatasetError> {
        let theirs = self.robot.clone();
        if theirs == robot.recorded_identity() {
            if self.heights != robot.file.mount_heights_m {
                return Err(crate::error::format(
                    path,
                    format!(
                        "field `heights`: {:?} are not the robot's mount heights {:?}: run `mpao theta select` again",
                        self.heights, robot.file.mount_heights_m
                    ),
                ));
            }
            return Ok(());
        }
        let name = |r: Option<RobotIdentity>| {
            r.map_or("the built-in Panda".to_string(), |r| r.to_string())
        };
        Err(crate::error::format(
            path,
            format!(
                "field `robot`: this Θ is for {}, the robot asked for is {} (use data made with that robot, or `mpao theta select --robot` for a world)",
                name(theirs),
                name(robot.recorded_identity())
            ),
        ))
    }

    /// The file a world keeps `robot`'s Θ in: `theta.json` for the built-in Panda,
    /// `theta-NAME.json` for another (its name is an id).
    pub fn path_in(world_dir: &std::path::Path, robot: &Robot) -> std::path::PathBuf {
        if robot.is_builtin_panda() {
            world_dir.join("theta.json")
        } else {
            world_dir.join(format!("theta-{}.json", robot.file.name))
        }
    }

    /// The candidate for `object` with arm `arm` and mount height `height` (indices) at
    /// fractional grid coordinates (`row`, `col`) ([`grid_position_at`]): Θ's own cells at whole
    /// coordinates, the finer grid's between them.
    pub fn candidate_at(
        &self,
        object: &ArticulatedObject,
        (row, col): (f64, f64),
        height: usize,
        arm: usize,
    ) -> Candidate {
        let (x, y) = grid_position_at(object, row, col);
        Candidate::facing(object, x, y, self.heights[height], self.arms[arm].clone())
    }

    /// The candidate with flat index `i` for `object`.
    pub fn candidate(&self, object: &ArticulatedObject, i: usize) -> Candidate {
        let t = ThetaIndex::from_flat(i);
        let (x, y) = grid_position(object, t.row, t.col);
        Candidate::facing(
            object,
            x,
            y,
            self.heights[t.height],
            self.arms[t.arm].clone(),
        )
    }
}

/// The cells of the grid at half Θ's spacing (5 cm) that are not Θ's own, as fractional grid
/// coordinates (row, column), rows outermost: the finer grid of base placements.
pub fn cells_between() -> Vec<(f64, f64)> {
    (0..2 * ROWS - 1)
        .flat_map(|r| (0..2 * COLS - 1).map(move |c| (r, c)))
        .filter(|(r, c)| r % 2 == 1 || c % 2 == 1)
        .map(|(r, c)| (r as f64 / 2.0, c as f64 / 2.0))
        .collect()
}

/// `n` arm configurations drawn uniformly within the joint limits (the paper draws 20 and keeps 10).
pub fn random_arm_pool(chain: &SerialChain, n: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            chain
                .joints()
                .iter()
                .map(|j| rng.random_range(j.sampling_range()))
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The finer grid: every cell at half spacing over Θ's extent except Θ's own, each once.
    #[test]
    fn the_cells_between_are_the_half_grid_without_thetas_own() {
        let cells = cells_between();
        assert_eq!(cells.len(), (2 * ROWS - 1) * (2 * COLS - 1) - ROWS * COLS);
        for &(r, c) in &cells {
            assert!(
                r.fract() != 0.0 || c.fract() != 0.0,
                "({r}, {c}) is Θ's own cell"
            );
            assert!(
                (0.0..=(ROWS - 1) as f64).contains(&r) && (0.0..=(COLS - 1) as f64).contains(&c)
            );
        }
        let mut sorted = cells.clone();
        sorted.sort_by(|a, b| a.partial_cmp(b).unwrap());
        sorted.dedup();
        assert_eq!(sorted.len(), cells.len());
    }

    #[test]
    fn theta_files_round_trip_and_bad_ones_name_the_file_and_field() {
        let dir = std::env::temp_dir().join(format!("mpao_theta_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("theta.json");
        let theta = ThetaSet {
            arms: (0..ARMS).map(|i| vec![0.1 * i as f64; 7]).collect(),
            provenance: "test".into(),
            ..Default::default()
        };
        std::fs::write(&path, serde_json::to_string(&theta).unwrap()).unwrap();
        assert_eq!(ThetaSet::read(&path, 7).unwrap(), theta);
        // A 6-joint robot cannot use it; a NaN joint is refused; so is a file that is not JSON.
        for (text, dof, says) in [
            (serde_json::to_string(&theta).unwrap(), 6, "field `arms`"),
            (
                serde_json::to_string(&theta)
                    .unwrap()
                    .replacen("0.1", "NaN", 1),
                7,
                "not a Θ file",
            ),
            ("{\"arms\": 3".to_string(), 7, "not a Θ file"),
            (
                serde_json::to_string(&ThetaSet {
                    heights: [1.0, 0.5, 1.2, 1.3],
                    ..theta.clone()
                })
                .unwrap(),
                7,
                "field `heights`",
            ),
        ] {
            std::fs::write(&path, text).unwrap();
            let e = ThetaSet::read(&path, dof).unwrap_err().to_string();
            assert!(e.contains("theta.json") && e.contains(says), "{e}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn index_round_trips_and_channels_are_arm_major() {
        assert_eq!(SIZE, 7040);
        for i in [0, 1, 15, 16, 175, 176, 703, 704, SIZE - 1] {
            assert_eq!(ThetaIndex::from_flat(i).flat(), i);
        }
        // 704 candidates per arm, 176 per height, 16 per row.
        let t = ThetaIndex::from_flat(704 * 3 + 176 * 2 + 16 * 5 + 7);
        assert_eq!((t.arm, t.height, t.row, t.col), (3, 2, 5, 7));
        assert_eq!(
            t.arm * HEIGHTS.len() + t.height,
            14,
            "channel of the 40 × 11 × 16 output"
        );
    }
}
