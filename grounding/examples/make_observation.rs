//! Writes the shipped example observation (`domains/observations/near_here/`):
//!
//!     cargo run -p migu-grounding --example make_observation -- domains/observations/near_here
fn main() {
    let dir = std::path::PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "domains/observations/near_here".into()),
    );
    std::fs::create_dir_all(&dir).expect("create the folder");
    match migu_grounding::synthetic::two_regions(&dir) {
        Ok(p) => println!("wrote {}", p.display()),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    }
}
