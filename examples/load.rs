fn main() {
    for r in ["wolfgang", "darwin", "sigmaban"] {
        match upright::model::RobotModel::bundled(r) {
            Ok(m) => println!("{r}: ok mass {:.3}", m.mass_kg()),
            Err(e) => println!("{r}: {e}"),
        }
    }
}
