use placement::*;
use glam::DVec3;
fn main() {
    let path = std::path::PathBuf::from(std::env::args().nth(1).unwrap());
    let lenses = read_lenses(&path).unwrap();
    let pos: Vec<DVec3> = lenses.iter().map(|l| l.position).collect();
    let sp = median_spacing(&pos);
    let eyes = split_eyes(&pos, sp, 3.0).unwrap();
    for e in eyes {
        let p: Vec<DVec3> = e.iter().map(|&i| pos[i]).collect();
        let a: Vec<DVec3> = e.iter().map(|&i| lenses[i].axis.unwrap()).collect();
        let s = median_spacing(&p);
        let t = triangulate_eye(&p, &a, s, &ReconstructOptions::DEFAULT).unwrap();
        let mut ef: std::collections::HashMap<(u32,u32), Vec<usize>> = Default::default();
        for (f, tr) in t.iter().enumerate() { for k in 0..3 { let (x,y)=(tr[k],tr[(k+1)%3]); ef.entry((x.min(y),x.max(y))).or_default().push(f);} }
        let n = |tr: &[u32;3]| { let [x,y,z]=tr.map(|v| p[v as usize]); (y-x).cross(z-x).normalize() };
        let bnd: std::collections::HashSet<usize> = ef.values().filter(|f| f.len()==1).map(|f| f[0]).collect();
        let mut folds: Vec<(f64,bool,bool, f64)> = ef.values().filter(|f| f.len()==2).map(|f| {
            let ang = n(&t[f[0]]).dot(n(&t[f[1]])).clamp(-1.,1.).acos().to_degrees();
            let q = |tr: &[u32;3]| { let [x,y,z]=tr.map(|v| p[v as usize]); let l=(y-x).length().max((z-y).length()).max((x-z).length()); (y-x).cross(z-x).length()/(l*l) };
            (ang, bnd.contains(&f[0]), bnd.contains(&f[1]), q(&t[f[0]]).min(q(&t[f[1]])))
        }).collect();
        folds.sort_by(|a,b| b.0.total_cmp(&a.0));
        println!("eye {} lenses, spacing {s}", p.len());
        for (e, fs) in ef.iter() { if fs.len()==2 { let ang = n(&t[fs[0]]).dot(n(&t[fs[1]])).clamp(-1.,1.).acos().to_degrees(); if ang > 30.0 {
            for &f in fs { let tr = t[f]; let nb = (0..3).filter(|&k| { let (x,y)=(tr[k],tr[(k+1)%3]); ef[&(x.min(y),x.max(y))].len()==1 }).count();
              let rimv: Vec<bool> = tr.iter().map(|&v| ef.iter().any(|(k,f)| f.len()==1 && (k.0==v||k.1==v))).collect();
              let [x,y,z]=tr.map(|v| p[v as usize]); let l=[(y-x).length()/s,(z-y).length()/s,(x-z).length()/s];
              println!("   edge {e:?} face {f} {tr:?} boundary edges {nb} rim verts {rimv:?} lens {l:.2?}"); } } } }
        for f in folds.iter().take(3) { println!("  {:.1}° boundary {} {} minq {:.3}", f.0, f.1, f.2, f.3); }
        let over20 = folds.iter().filter(|f| f.0>20.0).count();
        println!("  >20°: {over20}, >10°: {}", folds.iter().filter(|f| f.0>10.0).count());
    }
}
#[allow(dead_code)]
fn unused() {}
