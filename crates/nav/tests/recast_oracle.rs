//! The `physical` fidelity against an independent oracle: Recast with the same settings on the
//! same generated scenes, and `polyanya` for exact any-angle paths over its polygons (helpers in
//! `oracle/`). Island counts must be equal, navigable area within 5 %, geodesics within 2 %. Both
//! fidelities against the real Recast/Detour on any scene file, with timings, is the parity
//! report (`benches/parity.rs`, docs/navigation.md).

mod oracle;

use modnav_nav::{NavMesh, NavSettings, Navigator};
use oracle::*;

#[test]
fn generated_apartments_agree_with_recast() {
    let s = NavSettings::objectnav();
    for seed in [0u64, 1, 2] {
        let dir = tempfile::tempdir().unwrap();
        let r = modnav_scene::synth::generate(
            &modnav_scene::synth::GenOptions { seed, rooms: 4, floors: 1, detail: 1 },
            dir.path(),
        )
        .unwrap();
        let scene = modnav_scene::load_scene(&r.scene_instance, None).unwrap();
        let soup = scene.collision_triangles(true);
        let (poly, detail) = recast(&soup.positions, &soup.triangles, &s);
        let ours = Navigator::new(NavMesh::build(&soup, &s).unwrap());
        let polys = polygons_xz(&poly);
        let (ra, oa) = (area(&polys), ours.area());
        assert_eq!(
            ours.num_islands(),
            islands(&poly),
            "seed {seed}: island count (Recast {} polygons)",
            poly.polygon_count()
        );
        assert!((oa - ra).abs() / ra < 0.05, "seed {seed}: area {oa} m² vs Recast {ra} m²");
        let mesh = polyanya::Mesh::try_from(polyanya::RecastFullMesh::new(poly, detail)).unwrap();
        let mut worst = 0f32;
        let tm = parry3d::shape::TriMesh::new(soup.positions, soup.triangles).unwrap();
        for (a, b, g, r) in geodesic_pairs(&ours, &mesh, seed, 40) {
            let err = (g - r).abs() / r;
            worst = worst.max(err);
            assert!(err < 0.02, "seed {seed}: geodesic {g} vs Recast+polyanya {r} from {a:?} to {b:?}");
            // Physically: the agent's cylinder never touches the scene along modnav's path.
            assert!(!path_hits(&tm, &s, &ours.find_path(a, b).points, 0.0), "seed {seed}: path {a:?} → {b:?} hits");
        }
        eprintln!(
            "seed {seed}: islands {}, area {oa:.2} vs {ra:.2} m², worst geodesic error {:.2} %",
            ours.num_islands(),
            worst * 100.0
        );
    }
}
