// A misspelt option names itself and lists the ones there are.
dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml", f32, batches);

fn main() {}
