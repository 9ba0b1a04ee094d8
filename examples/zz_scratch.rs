use posture_opt::dynamics::{kinematics, Data, com};
use posture_opt::model::Model;
fn main() {
    let m = Model::load("target/robot-table/simple_humanoid.json").unwrap();
    let mut d = Data::new(&m);
    let args: Vec<f64> = std::env::args().skip(1).map(|a| a.parse().unwrap()).collect();
    let mut q = posture_opt::dynamics::neutral(&m);
    for (k, v) in args.iter().enumerate() { q[3 + k] = *v; }
    kinematics::forward_kinematics(&m, &mut d, &q);
    let f = m.feet.unwrap();
    for s in 0..2 { println!("foot {} origin {:?} angle {:.4} heel {:?} toe {:?}", s, d.origin[f[s].foot], d.angle[f[s].foot], d.point_position(&m, f[s].heel), d.point_position(&m, f[s].toe_tip)); }
    for b in 0..m.nv { println!("{:16} origin {:?} angle {:.3}", m.joint_name[b], d.origin[b], d.angle[b]); }
    println!("com {:?}", com::center_of_mass(&m, &mut d));
}
