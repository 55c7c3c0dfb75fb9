//! The self-collision pairs of an arm and their distances at its middle
//! configuration:
//! `cargo run -p zd-collision --example distances -- ARM.urdf BASE TIP [SRDF] [PACKAGE_DIR]`.

use std::path::PathBuf;

use zd_collision::{CollisionConfig, CollisionModel};
use zd_kinematics::{ChainSpec, SerialChain};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [urdf, base, tip, rest @ ..] = args.as_slice() else {
        return Err("usage: distances ARM.urdf BASE TIP [SRDF] [PACKAGE_DIR]".into());
    };
    let chain = SerialChain::from_urdf_file(urdf, &ChainSpec::new(Some(base), Some(tip)))?;
    let config = CollisionConfig {
        srdf: rest.first().map(PathBuf::from),
        package_path: rest.get(1).map(PathBuf::from).into_iter().collect(),
        d_influence: 10.0,
        ..CollisionConfig::default()
    };
    let model = CollisionModel::from_urdf_file(&chain, urdf.as_ref(), &config, &[])?;
    let mut data = model.data(&chain);
    let q = chain.middle_configuration();
    model.update(&chain, &q, &mut data)?;
    println!(
        "{} shapes, {} pairs",
        model.link_shapes(),
        model.pair_count()
    );
    for near in data.near() {
        let (a, b) = model.pair_names(near.pair).unwrap_or(("?", "?"));
        println!("{a:>20} {b:>20} {:+.6} m", near.distance);
    }
    Ok(())
}
