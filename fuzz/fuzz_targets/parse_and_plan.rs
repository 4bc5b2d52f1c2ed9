//! Any bytes, read as a domain followed by a problem (split at the first NUL), must be
//! refused with an error or parsed, grounded and searched without a panic.
//!
//!     cargo +nightly fuzz run parse_and_plan -- -max_total_time=600
#![no_main]

use libfuzzer_sys::fuzz_target;
use migu_pddl::{SearchConfig, parse_domain, parse_problem, solve};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let (d, p) = text.split_once('\0').unwrap_or((&text, ""));
    if let (Ok(domain), Ok(problem)) = (parse_domain("d", d), parse_problem("p", p)) {
        let cfg = SearchConfig { max_expansions: Some(1000), ..SearchConfig::default() };
        let _ = solve(&domain, &problem, &cfg);
    }
});
