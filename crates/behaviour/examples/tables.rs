//! Prints the transition table and Mermaid diagram of each machine, for docs/behaviour.md:
//! `cargo run -p behaviour --example tables`.

use behaviour::MachineKind;

fn main() {
    for m in MachineKind::ALL {
        println!("### `{}`\n", m.name());
        println!("{}", m.transition_table());
        println!("```mermaid\n{}```\n", m.mermaid());
    }
}
