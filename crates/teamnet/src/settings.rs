//! Validated settings of the team transport: team name, endpoints, scouting,
//! staleness. The key is not a setting: it is read from a file or the
//! environment ([`crate::TeamKey`]), never from the repository.

use std::time::Duration;

use blackboard::RobotId;

/// How a robot joins the team network.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TeamSettings {
    /// The team's name: the first chunk of every key expression.
    pub team: String,
    /// This robot.
    pub robot: RobotId,
    /// Endpoints to connect to, e.g. `tcp/127.0.0.1:7447`.
    pub connect: Vec<String>,
    /// Endpoints to listen on.
    pub listen: Vec<String>,
    /// Find peers by UDP multicast (off: only the explicit endpoints).
    pub multicast_scouting: bool,
    /// Entries older than this are ignored.
    pub stale: Duration,
}

/// A setting that cannot be used.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum SettingsError {
    /// The team name is empty or not a single key-expression chunk.
    #[error("team name {0:?} must be 1 to 32 of [A-Za-z0-9_-]")]
    Team(String),
    /// An endpoint is not `tcp/HOST:PORT` or `udp/HOST:PORT`.
    #[error("endpoint {0:?} must be tcp/HOST:PORT or udp/HOST:PORT")]
    Endpoint(String),
    /// No endpoint and no scouting: the robot would hear nobody.
    #[error("no connect or listen endpoint and multicast scouting off: no teammate can be reached")]
    Unreachable,
    /// A teammate on this machine was asked for, but this robot listens on no
    /// fixed port it could connect to.
    #[error(
        "a teammate on this machine connects to this robot's listen endpoints: none with a fixed port"
    )]
    NoListener,
    /// The staleness limit (`team.stale_ms`) is out of its bound.
    #[error(transparent)]
    Stale(#[from] bounds::BoundError),
}

impl TeamSettings {
    /// Checks every field.
    ///
    /// # Errors
    /// The first [`SettingsError`].
    pub fn validate(&self) -> Result<(), SettingsError> {
        let t = &self.team;
        if t.is_empty()
            || t.len() > 32
            || !t
                .bytes()
                .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-')
        {
            return Err(SettingsError::Team(t.clone()));
        }
        for e in self.connect.iter().chain(&self.listen) {
            validate_endpoint(e)?;
        }
        if self.connect.is_empty() && self.listen.is_empty() && !self.multicast_scouting {
            return Err(SettingsError::Unreachable);
        }
        let ms = u64::try_from(self.stale.as_millis()).unwrap_or(u64::MAX);
        bounds::count_in("team.stale_ms", ms, 1..=60_000)?;
        Ok(())
    }

    /// Where robot `robot` publishes.
    #[must_use]
    pub fn key_expr(&self, robot: RobotId) -> String {
        format!("{}{robot}/global", self.prefix())
    }

    /// What every robot key of the team starts with.
    #[must_use]
    pub fn prefix(&self) -> String {
        format!("{}/robot/", self.team)
    }

    /// Robot `robot` on this machine (e.g. a simulated teammate): it connects
    /// to this robot's listen endpoints, with unspecified hosts (`0.0.0.0`,
    /// `[::]`) made loopback, listens on none and does not scout; team name
    /// and staleness as here.
    ///
    /// # Errors
    /// A bad listen endpoint, or none with a fixed port (port 0 is chosen by
    /// the system when listening: nobody knows it to connect to).
    pub fn local_teammate(&self, robot: RobotId) -> Result<Self, SettingsError> {
        let connect = self
            .listen
            .iter()
            .map(|e| loopback(e))
            .collect::<Result<Vec<_>, _>>()?;
        if connect.is_empty() {
            return Err(SettingsError::NoListener);
        }
        Ok(Self {
            robot,
            connect,
            listen: Vec::new(),
            multicast_scouting: false,
            ..self.clone()
        })
    }

    /// The key expression matching every robot's entry.
    #[must_use]
    pub fn subscription(&self) -> String {
        format!("{}*/global", self.prefix())
    }
}

fn validate_endpoint(e: &str) -> Result<(), SettingsError> {
    let bad = || SettingsError::Endpoint(e.into());
    let addr = e
        .strip_prefix("tcp/")
        .or_else(|| e.strip_prefix("udp/"))
        .ok_or_else(bad)?;
    let (host, port) = addr.rsplit_once(':').ok_or_else(bad)?;
    if host.is_empty() || port.parse::<u16>().is_err() || addr.contains(['#', '?', ' ']) {
        return Err(bad());
    }
    Ok(())
}

/// Listen endpoint `e` as somebody on this machine connects to it.
fn loopback(e: &str) -> Result<String, SettingsError> {
    validate_endpoint(e)?;
    let (proto, addr) = e.split_at(4);
    let (host, port) = addr
        .rsplit_once(':')
        .ok_or_else(|| SettingsError::Endpoint(e.into()))?;
    if port.parse::<u16>() == Ok(0) {
        return Err(SettingsError::NoListener);
    }
    let host = match host {
        "0.0.0.0" => "127.0.0.1",
        "[::]" => "[::1]",
        h => h,
    };
    Ok(format!("{proto}{host}:{port}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> TeamSettings {
        TeamSettings {
            team: "socrob".into(),
            robot: 1,
            connect: vec!["tcp/127.0.0.1:7447".into()],
            listen: vec!["udp/127.0.0.1:7448".into()],
            multicast_scouting: false,
            stale: Duration::from_millis(500),
        }
    }

    #[test]
    fn key_space_and_validation() {
        let s = settings();
        assert_eq!(s.validate(), Ok(()));
        assert_eq!(s.key_expr(3), "socrob/robot/3/global");
        assert_eq!(s.subscription(), "socrob/robot/*/global");
        let with = |f: fn(&mut TeamSettings)| {
            let mut s = settings();
            f(&mut s);
            s.validate()
        };
        assert!(matches!(
            with(|s| s.team = "a/b".into()),
            Err(SettingsError::Team(_))
        ));
        assert!(matches!(
            with(|s| s.team = "*".into()),
            Err(SettingsError::Team(_))
        ));
        assert!(matches!(
            with(|s| s.connect = vec!["quic/127.0.0.1:1".into()]),
            Err(SettingsError::Endpoint(_))
        ));
        assert!(matches!(
            with(|s| s.listen = vec!["tcp/127.0.0.1:99999".into()]),
            Err(SettingsError::Endpoint(_))
        ));
        assert_eq!(
            with(|s| {
                s.connect.clear();
                s.listen.clear();
            }),
            Err(SettingsError::Unreachable)
        );
        assert_eq!(
            with(|s| s.stale = Duration::ZERO),
            Err(SettingsError::Stale(bounds::BoundError {
                name: "team.stale_ms",
                value: 0.0,
                bound: bounds::Bound::Within(bounds::Interval::closed(1.0, 60_000.0)),
            }))
        );
    }

    #[test]
    fn a_local_teammate_connects_to_the_listen_endpoints() {
        let mut s = settings();
        s.listen = vec!["tcp/0.0.0.0:7447".into(), "udp/[::]:7448".into()];
        s.listen.push("tcp/127.0.0.1:7449".into());
        let t = s.local_teammate(2).unwrap();
        assert_eq!(t.robot, 2);
        assert_eq!(
            t.connect,
            ["tcp/127.0.0.1:7447", "udp/[::1]:7448", "tcp/127.0.0.1:7449"]
        );
        assert!(t.listen.is_empty() && !t.multicast_scouting);
        assert_eq!((t.team.as_str(), t.stale), ("socrob", s.stale));
        assert_eq!(t.validate(), Ok(()));
        s.listen = vec!["tcp/127.0.0.1:0".into()];
        assert_eq!(s.local_teammate(2), Err(SettingsError::NoListener));
        s.listen.clear();
        assert_eq!(s.local_teammate(2), Err(SettingsError::NoListener));
        s.listen = vec!["quic/127.0.0.1:7447".into()];
        assert!(matches!(
            s.local_teammate(2),
            Err(SettingsError::Endpoint(_))
        ));
    }
}
