//! The team's `worldstate` message to the referee box.
//!
//! The RefBox checks only the top-level keys (`type` = `"worldstate"`, `ageMs`,
//! `teamName`, `intention`, and the arrays `robots`, `balls`, `obstacles`) and
//! logs the message whole; the layout of the array entries below follows the
//! MSL worldstate description as teams publish it and is not checked by the
//! RefBox. Units are SI, world frame (origin at the field centre).

use serde::Serialize;

/// One robot of the team.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobotState {
    /// Player number.
    pub id: u8,
    /// `[x m, y m, heading rad]`.
    pub pose: [f64; 3],
    /// `[vx m/s, vy m/s, turn rate rad/s]`, when known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub velocity: Option<[f64; 3]>,
    /// What the robot is doing, free text.
    pub intention: String,
}

/// A ball the team sees.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BallState {
    /// `[x m, y m, z m]`.
    pub position: [f64; 3],
    /// `[vx, vy, vz]` m/s, when known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub velocity: Option<[f64; 3]>,
    /// In [0, 1].
    pub confidence: f64,
}

/// An obstacle (another robot) the team sees.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ObstacleState {
    /// `[x m, y m]`.
    pub position: [f64; 2],
    /// Radius, m.
    pub radius: f64,
    /// In [0, 1].
    pub confidence: f64,
}

/// What the team knows, as sent to the RefBox.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Worldstate {
    /// The team's name.
    pub team_name: String,
    /// What the team is doing, free text.
    pub intention: String,
    /// The team's robots.
    pub robots: Vec<RobotState>,
    /// Balls seen.
    pub balls: Vec<BallState>,
    /// Obstacles seen.
    pub obstacles: Vec<ObstacleState>,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Message<'a> {
    #[serde(rename = "type")]
    kind: &'static str,
    age_ms: u64,
    team_name: &'a str,
    intention: &'a str,
    robots: &'a [RobotState],
    balls: &'a [BallState],
    obstacles: &'a [ObstacleState],
}

impl Worldstate {
    /// The message as sent: JSON, then one NUL byte. `age_ms` is how old the
    /// data is when sent. Non-finite numbers (which JSON cannot carry) become
    /// `null`.
    #[must_use]
    pub fn encode(&self, age_ms: u64) -> Vec<u8> {
        let message = Message {
            kind: "worldstate",
            age_ms,
            team_name: &self.team_name,
            intention: &self.intention,
            robots: &self.robots,
            balls: &self.balls,
            obstacles: &self.obstacles,
        };
        // Serializing plain structs of numbers and strings into memory cannot
        // fail; an empty message would be refused by the RefBox, not crash us.
        let mut bytes = serde_json::to_vec(&message).unwrap_or_default();
        bytes.push(0);
        bytes
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encodes_the_keys_the_refbox_checks_and_ends_with_nul() {
        let ws = Worldstate {
            team_name: "SocRob".into(),
            intention: "defend".into(),
            robots: vec![RobotState {
                id: 1,
                pose: [-5.5, 0.25, 1.5],
                velocity: None,
                intention: "FollowBall".into(),
            }],
            balls: vec![BallState {
                position: [-3.0, 1.0, 0.0],
                velocity: Some([f64::NAN, 0.0, 0.0]),
                confidence: 1.0,
            }],
            obstacles: vec![],
        };
        let bytes = ws.encode(42);
        assert_eq!(bytes.last(), Some(&0));
        assert_eq!(bytes.iter().filter(|&&b| b == 0).count(), 1);
        let v: serde_json::Value = serde_json::from_slice(&bytes[..bytes.len() - 1]).unwrap();
        assert_eq!(v["type"], "worldstate");
        assert_eq!(v["ageMs"], 42);
        assert_eq!(v["teamName"], "SocRob");
        assert_eq!(v["intention"], "defend");
        assert_eq!(v["robots"][0]["pose"][0], -5.5);
        assert!(v["robots"][0].get("velocity").is_none());
        assert!(v["balls"][0]["velocity"][0].is_null());
        assert!(v["obstacles"].as_array().unwrap().is_empty());
    }
}
