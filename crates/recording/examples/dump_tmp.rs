//! TEMPORARY (pose5): one line per cycle of a recording.
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let rec = recording::Recording::read(std::path::Path::new(&path)).unwrap();
    for v in recording::scene::recording_views(&rec).unwrap() {
        let k = v.keeper.as_ref().map(|p| format!("{:6.3} {:6.3} {:6.3}", p.position[0], p.position[1], p.heading_rad)).unwrap_or_default();
        let b = v.ball.as_ref().map(|b| format!("{:6.3} {:6.3} {} v {:?}", b.position[0], b.position[1], b.status, b.velocity_mps)).unwrap_or_default();
        let t = v.target.map(|t| format!("{:6.3} {:6.3}", t[0], t[1])).unwrap_or_default();
        println!("{:7.3} {:12} {:12} k {} | b {} | u {:5.2} w {:5.2} | tgt {}", v.time_s, v.behaviour, v.task, k, b, v.command.linear_mps, v.command.angular_radps, t);
    }
}
