fn main() { eprintln!("deckvib-server: not built yet"); std::process::exit(1); }
