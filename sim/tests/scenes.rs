//! Scene files: every built-in scene is valid, and bad scenes fail before the run with a clear
//! message that points at the offending line and column.

use integrals::kernels::BuiltIn;
use sim::scene::{self, BoundaryModel, KernelChoice, Overrides, Scene};

fn quick() -> Overrides {
    Overrides {
        quick: true,
        ..Default::default()
    }
}

const GOOD: &str = r#"
name = "box"
[domain]
min = [-0.1, -0.1]
max = [1.1, 1.1]
[fluid]
spacing = 0.05
[[fluid.blocks]]
min = [0.0, 0.0]
max = [0.5, 0.5]
[[boundaries]]
name = "floor"
polygon = [[-0.1, -0.1], [1.1, -0.1], [1.1, 0.0], [-0.1, 0.0], [-0.1, -0.1]]
[physics]
kernel = "wendland4"
gravity = [0.0, -9.81]
boundary_model = "mls-contact"
[run]
end_time = 0.1
output_interval = 0.05
"#;

fn parse(src: &str) -> Result<Scene, scene::SceneError> {
    Scene::parse(src, "test.toml", &Overrides::default())
}

/// Replaces the first occurrence of `from` in the good scene.
fn bad(from: &str, to: &str) -> scene::SceneError {
    assert!(GOOD.contains(from), "{from}");
    let src = GOOD.replacen(from, to, 1);
    parse(&src).expect_err("the scene should be rejected")
}

/// The 1-based line of the first occurrence of `needle` in `src`.
fn line_of(src: &str, needle: &str) -> usize {
    src.lines()
        .position(|l| l.contains(needle))
        .expect("needle")
        + 1
}

#[test]
fn every_builtin_scene_is_valid_at_quick_resolution() {
    for (name, _) in scene::BUILTIN {
        for model in BoundaryModel::ALL {
            let ov = Overrides {
                model: Some(model),
                ..quick()
            };
            let s = scene::load(name, &ov).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(!s.particles.is_empty() && !s.triangles.is_empty(), "{name}");
            assert_eq!(s.model, model);
        }
    }
}

#[test]
fn the_good_scene_parses() {
    let s = parse(GOOD).unwrap();
    assert_eq!(s.name, "box");
    assert_eq!(s.kernel, KernelChoice::Compact(BuiltIn::Wendland4));
    assert_eq!(s.particles.len(), 100);
    // The floor, refined to triangles of about one spacing.
    let area: f64 = s
        .triangles
        .iter()
        .map(|t| sim::geometry::orient(t.vertices[0], t.vertices[1], t.vertices[2]) / 2.0)
        .sum();
    assert!((area - 0.12).abs() < 1e-12, "{area}");
}

#[test]
fn toml_syntax_errors_give_line_and_column() {
    let e = bad("spacing = 0.05", "spacing = = 0.05");
    let line = line_of(GOOD, "spacing = 0.05");
    assert_eq!(e.location.map(|l| l.0), Some(line), "{e}");
    assert!(e.message.contains(&format!("line {line}")), "{e}");
}

#[test]
fn wrong_types_and_unknown_fields_give_line_and_column() {
    let e = bad("spacing = 0.05", "spacing = \"fine\"");
    assert_eq!(
        e.location.map(|l| l.0),
        Some(line_of(GOOD, "spacing = 0.05")),
        "{e}"
    );
    let e = bad("spacing = 0.05", "spacing = 0.05\nspaceing = 0.01");
    assert!(e.message.contains("spaceing"), "{e}");
    assert!(e.location.is_some(), "{e}");
}

#[test]
fn non_positive_spacing_is_rejected() {
    for v in ["0.0", "-0.05"] {
        let e = bad("spacing = 0.05", &format!("spacing = {v}"));
        assert!(
            e.message
                .contains("fluid.spacing must be a positive number"),
            "{e}"
        );
        let line = line_of(GOOD, "spacing = 0.05");
        assert_eq!(e.location, Some((line, 11)), "{e}");
    }
}

#[test]
fn unknown_kernel_lists_the_builtin_ones() {
    let e = bad("\"wendland4\"", "\"wendland3\"");
    assert!(e.message.contains("unknown kernel `wendland3`"), "{e}");
    for k in BuiltIn::ALL {
        assert!(e.message.contains(k.info().name), "{e}");
    }
    assert_eq!(e.location.map(|l| l.0), Some(line_of(GOOD, "kernel =")));
}

#[test]
fn a_gaussian_kernel_is_refused_with_the_reason() {
    let e = bad("\"wendland4\"", "\"gaussian:2.5\"");
    assert!(e.message.contains("needs a compact kernel"), "{e}");
    assert_eq!(e.location.map(|l| l.0), Some(line_of(GOOD, "kernel =")));
}

#[test]
fn unknown_boundary_model_is_rejected() {
    let e = bad("\"mls-contact\"", "\"mls\"");
    assert!(e.message.contains("unknown boundary model `mls`"), "{e}");
    assert!(e.message.contains("mls-barycentric"), "{e}");
}

#[test]
fn unclosed_polygon_is_rejected() {
    let e = bad(", [-0.1, -0.1]]", "]");
    assert!(e.message.contains("is not closed"), "{e}");
    assert_eq!(e.location.map(|l| l.0), Some(line_of(GOOD, "polygon =")));
}

#[test]
fn self_intersecting_polygon_is_rejected() {
    let e = bad(
        "[[-0.1, -0.1], [1.1, -0.1], [1.1, 0.0], [-0.1, 0.0], [-0.1, -0.1]]",
        "[[-0.1, -0.1], [1.1, 0.0], [1.1, -0.1], [-0.1, 0.0], [-0.1, -0.1]]",
    );
    assert!(e.message.contains("intersects itself"), "{e}");
}

#[test]
fn fluid_overlapping_a_wall_is_rejected() {
    let e = bad("min = [0.0, 0.0]", "min = [0.0, -0.05]");
    assert!(e.message.contains("overlaps the wall `floor`"), "{e}");
    assert_eq!(
        e.location.map(|l| l.0),
        Some(line_of(GOOD, "min = [0.0, 0.0]"))
    );
}

#[test]
fn fluid_outside_the_domain_is_rejected() {
    let e = bad("max = [0.5, 0.5]", "max = [0.5, 1.5]");
    assert!(e.message.contains("outside the domain"), "{e}");
}

#[test]
fn missing_file_names_the_builtin_scenes() {
    let e = scene::load("no-such-scene", &Overrides::default()).unwrap_err();
    assert!(e.message.contains("dam-break"), "{e}");
}

const PROBE: &str = r#"
[[probes]]
name = "column"
start = [0.25, 0.0]
end = [0.25, 1.0]
points = 5
"#;

#[test]
fn probes_are_read_with_their_sample_points() {
    let s = parse(&format!("{GOOD}{PROBE}")).expect("valid");
    assert_eq!(s.probes.len(), 1);
    let p = &s.probes[0];
    assert_eq!((p.name.as_str(), p.points), ("column", 5));
    let pts = p.samples();
    assert_eq!(pts.len(), 5);
    assert_eq!((pts[0].y, pts[2].y, pts[4].y), (0.0, 0.5, 1.0));
    assert!(parse(GOOD).unwrap().probes.is_empty());
}

#[test]
fn bad_probes_are_rejected_with_their_line() {
    let src = format!("{GOOD}{PROBE}");
    let cases = [
        (
            "end = [0.25, 1.0]",
            "end = [0.25, 1.5]",
            "outside the domain",
        ),
        ("points = 5", "points = 0", "between 1 and"),
        ("name = \"column\"", "name = \" \"", "must not be empty"),
    ];
    for (from, to, what) in cases {
        let bad_src = src.replacen(from, to, 1);
        let e = parse(&bad_src).expect_err(what);
        assert!(e.message.contains(what), "{e}");
        assert_eq!(e.location.map(|l| l.0), Some(line_of(&bad_src, to)));
    }
    let twice = format!("{src}{}", PROBE.replace("points = 5", "points = 3"));
    let e = parse(&twice).expect_err("duplicate");
    assert!(e.message.contains("already a probe named `column`"), "{e}");
}

#[test]
fn a_solid_s_torque_reference_defaults_to_the_origin_and_must_be_finite() {
    let s = parse(GOOD).unwrap();
    assert_eq!(s.solids[0].name, "floor");
    assert_eq!(s.solids[0].reference, sim::geometry::P2::origin());
    let src = GOOD.replacen(
        "name = \"floor\"",
        "name = \"floor\"\nreference = [0.5, -0.25]",
        1,
    );
    let s = parse(&src).unwrap();
    assert_eq!(s.solids[0].reference, sim::geometry::P2::new(0.5, -0.25));
    for v in ["nan", "inf"] {
        let e = bad(
            "name = \"floor\"",
            &format!("name = \"floor\"\nreference = [{v}, 0.0]"),
        );
        assert!(
            e.message
                .contains("boundary `floor`: reference must be finite"),
            "{e}"
        );
        assert_eq!(
            e.location.map(|l| l.0),
            Some(line_of(GOOD, "name = \"floor\"") + 1)
        );
    }
}

#[test]
fn a_solid_s_surface_velocity_is_a_translation_and_a_rotation_about_a_given_centre() {
    let s = parse(GOOD).unwrap();
    assert!(!s.solids[0].velocity.moving());
    let lid =
        "name = \"floor\"\nvelocity = [1.0, 0.0]\nangular_velocity = 2.0\ncentre = [0.5, 0.0]";
    let s = parse(&GOOD.replacen("name = \"floor\"", lid, 1)).unwrap();
    let v = s.solids[0].velocity;
    assert!(v.moving() && v.rotating());
    // V + ω × (x − c) at (0.5, 1): (1, 0) + 2 (−1, 0).
    let at = v.at(sim::geometry::P2::new(0.5, 1.0));
    assert_eq!((at.x, at.y), (-1.0, 0.0));
    let line = line_of(GOOD, "name = \"floor\"") + 1;
    for (keys, message) in [
        (
            "angular_velocity = 2.0",
            "boundary `floor`: angular_velocity needs the centre of the rotation, centre = [x, y]",
        ),
        (
            "centre = [0.5, 0.0]",
            "boundary `floor`: centre is the centre of angular_velocity, which is not given",
        ),
        (
            "velocity = [nan, 0.0]",
            "boundary `floor`: velocity must be finite numbers",
        ),
        (
            "angular_velocity = inf\ncentre = [0.0, 0.0]",
            "boundary `floor`: angular_velocity must be finite",
        ),
    ] {
        let e = bad("name = \"floor\"", &format!("name = \"floor\"\n{keys}"));
        assert!(e.message.contains(message), "{e}");
        assert_eq!(e.location.map(|l| l.0), Some(line), "{e}");
    }
}

#[test]
fn no_slip_walls_need_viscosity_a_twin_and_no_friction() {
    let physics = "boundary_model = \"mls-contact\"";
    let with = |extra: &str| bad(physics, &format!("{physics}\n{extra}"));
    let line = line_of(GOOD, physics) + 1;
    let e = with("viscous_walls = \"sticky\"");
    assert!(
        e.message.contains("unknown physics.viscous_walls `sticky`"),
        "{e}"
    );
    assert_eq!(e.location.map(|l| l.0), Some(line), "{e}");
    let e = with("viscous_walls = \"no-slip\"");
    assert!(e.message.contains("needs a physics.viscosity > 0"), "{e}");
    let e = with("viscous_walls = \"no-slip\"\nviscosity = 0.01\nwall_friction = 0.01");
    assert!(e.message.contains("choose one"), "{e}");
    let src = GOOD.replace("\"wendland4\"", "\"cubic\"").replace(
        physics,
        &format!("{physics}\nviscous_walls = \"no-slip\"\nviscosity = 0.01"),
    );
    let e = parse(&src).expect_err("the B-spline has no twin");
    assert!(e.message.contains("Laplacian twin"), "{e}");
    let ok = GOOD.replace(
        physics,
        &format!("{physics}\nviscous_walls = \"no-slip\"\nviscosity = 0.01"),
    );
    assert!(parse(&ok).unwrap().no_slip);
    assert!(!parse(GOOD).unwrap().no_slip);
}

#[test]
fn a_fluid_block_may_have_holes_and_a_scene_a_reference_table() {
    let block = "min = [0.0, 0.0]\nmax = [0.5, 0.5]";
    let holed = "polygon = [[0.0, 0.0], [0.5, 0.0], [0.5, 0.5], [0.0, 0.5], [0.0, 0.0]]\n\
                 holes = [[[0.2, 0.2], [0.3, 0.2], [0.3, 0.3], [0.2, 0.3], [0.2, 0.2]]]";
    let full = parse(GOOD).unwrap().particles.len();
    let src = GOOD.replace(block, holed) + "[reference]\nr1 = 0.5\nomega = 2.0\n";
    let s = parse(&src).unwrap();
    // The lattice points of the 0.1 × 0.1 hole (4 of spacing 0.05) are cut out.
    assert_eq!(s.particles.len(), full - 4);
    assert!(s
        .particles
        .iter()
        .all(|p| !(0.2 < p.x && p.x < 0.3 && 0.2 < p.y && p.y < 0.3)));
    assert_eq!(s.reference.get("omega"), Some(&2.0));
    let e = parse(&GOOD.replace(block, &format!("{block}\nholes = []"))).unwrap_err();
    assert!(
        e.message.contains("`holes` are cut out of a `polygon`"),
        "{e}"
    );
    let e = parse(&(GOOD.to_string() + "[reference]\nr1 = nan\n")).unwrap_err();
    assert!(e.message.contains("reference.r1 must be finite"), "{e}");
}

#[test]
fn periodic_axes_are_checked() {
    let with = |src: &str, axes: &str| {
        src.replace(
            "max = [1.1, 1.1]\n",
            &format!("max = [1.1, 1.1]\nperiodic = {axes}\n"),
        )
    };
    // The floor spans the domain's width exactly: it stays inside, and the particles see it
    // across the seam.
    let s = parse(&with(GOOD, "[\"x\"]")).unwrap();
    assert_eq!(s.periodic, [true, false]);
    let period = s.periodicity().period;
    assert!(
        period[1].is_none() && (period[0].unwrap() - 1.2).abs() < 1e-12,
        "{period:?}"
    );
    assert_eq!(parse(GOOD).unwrap().periodic, [false, false]);
    let wide = GOOD.replace("[[-0.1, -0.1], [1.1, -0.1]", "[[-0.2, -0.1], [1.1, -0.1]");
    let wide = wide.replace("[-0.1, 0.0], [-0.1, -0.1]]", "[-0.2, 0.0], [-0.2, -0.1]]");
    let e = parse(&with(&wide, "[\"x\"]")).unwrap_err();
    assert!(
        e.message
            .contains("wall `floor` reaches across the periodic boundary"),
        "{e}"
    );
    let e = parse(&with(GOOD, "[\"z\"]")).unwrap_err();
    assert!(e.message.contains("unknown axis `z`"), "{e}");
    let e = parse(&with(GOOD, "[\"x\", \"x\"]")).unwrap_err();
    assert!(e.message.contains("`x` twice"), "{e}");
    let coarse = with(GOOD, "[\"x\"]").replace("spacing = 0.05", "spacing = 0.2");
    let e = parse(&coarse).unwrap_err();
    assert!(e.message.contains("less than 3 support radii"), "{e}");
}

/// `[boundaries.motion]`: a prescribed rigid motion, its keys read as given, and every
/// inconsistent combination a clear error at the motion's table.
#[test]
fn a_solid_may_move_and_bad_motions_are_errors_at_their_table() {
    let floor = "polygon = [[-0.1, -0.1], [1.1, -0.1], [1.1, 0.0], [-0.1, 0.0], [-0.1, -0.1]]";
    let with =
        |motion: &str| GOOD.replacen(floor, &format!("{floor}\n[boundaries.motion]\n{motion}"), 1);
    let s = parse(&with(
        "amplitude = [0.1, 0.0]\nangular_frequency = 2.0\nphase = [0.5, 0.0]\nangular_velocity = 1.5\ncentre = [0.5, -0.05]",
    ))
    .unwrap();
    let m = s.solids[0].motion.expect("a motion");
    assert_eq!(m.amplitude, sim::geometry::V2::new(0.1, 0.0));
    assert_eq!((m.angular_frequency, m.angular_velocity), (2.0, 1.5));
    assert_eq!(m.phase.x, 0.5);
    assert_eq!(m.centre, sim::geometry::P2::new(0.5, -0.05));
    assert!(parse(GOOD).unwrap().solids[0].motion.is_none());
    let table_line = line_of(&with("velocity = [1.0, 0.0]"), "[boundaries.motion]");
    for (motion, message) in [
        ("", "no motion given"),
        ("velocity = [0.0, 0.0]", "no motion given"),
        ("amplitude = [0.1, 0.0]", "need `angular_frequency`"),
        ("angular_velocity = 1.0", "needs the point it turns about"),
        (
            "angle_amplitude = 0.2\nangular_frequency = 1.0",
            "needs the point it turns about",
        ),
    ] {
        let e = parse(&with(motion)).expect_err(motion);
        assert!(e.message.contains(message), "{motion}: {e}");
        assert!(
            e.message.contains("boundary `floor`: motion"),
            "{motion}: {e}"
        );
        assert_eq!(e.location.map(|l| l.0), Some(table_line), "{motion}: {e}");
    }
    for (motion, message) in [
        ("velocity = [nan, 0.0]", "motion.velocity must be finite"),
        (
            "amplitude = [0.1, 0.0]\nangular_frequency = -1.0",
            "angular_frequency must be positive",
        ),
        (
            "velocity = [1.0, 0.0]\nangular_frequency = 2.0",
            "neither is given",
        ),
        (
            "velocity = [1.0, 0.0]\ncentre = [0.0, 0.0]",
            "centre of a rotation",
        ),
        ("velocity = [1.0, 0.0]\nspin = 2.0", "unknown field `spin`"),
    ] {
        let e = parse(&with(motion)).expect_err(motion);
        assert!(e.message.contains(message), "{motion}: {e}");
        assert!(e.location.is_some(), "{motion}: {e}");
    }
    // A surface velocity (a solid that stays put) and a motion together.
    let src = with("velocity = [1.0, 0.0]").replacen(
        "name = \"floor\"",
        "name = \"floor\"\nvelocity = [0.5, 0.0]",
        1,
    );
    let e = parse(&src).expect_err("both");
    assert!(
        e.message
            .contains("cannot be given with `[boundaries.motion]`"),
        "{e}"
    );
}

/// `[boundaries.body]`: a free body needs exactly one of `density` or `mass`, positive, and
/// cannot also have a prescribed motion or a surface velocity.
#[test]
fn a_free_body_needs_its_mass_and_nothing_that_moves_it_otherwise() {
    let floor = "polygon = [[-0.1, -0.1], [1.1, -0.1], [1.1, 0.0], [-0.1, 0.0], [-0.1, -0.1]]";
    let with = |body: &str| GOOD.replacen(floor, &format!("{floor}\n{body}"), 1);
    let s = parse(&with("[boundaries.body]\ndensity = 500.0\nrotates = false")).unwrap();
    let b = s.solids[0].body.expect("a body");
    assert_eq!(
        (b.density, b.mass, b.rotates, b.vertical_only),
        (Some(500.0), None, false, false)
    );
    for (body, message) in [
        ("[boundaries.body]\n", "exactly one of `density`"),
        (
            "[boundaries.body]\ndensity = 1.0\nmass = 2.0",
            "exactly one of `density`",
        ),
        (
            "[boundaries.body]\ndensity = -1.0",
            "body.density must be positive",
        ),
        (
            "[boundaries.body]\nmass = nan",
            "body.mass must be positive",
        ),
        (
            "[boundaries.body]\ndensity = 1.0\n[boundaries.motion]\nvelocity = [1.0, 0.0]",
            "cannot be given with `[boundaries.body]`",
        ),
        (
            "velocity = [1.0, 0.0]\n[boundaries.body]\ndensity = 1.0",
            "cannot be given with `[boundaries.body]`",
        ),
    ] {
        let e = parse(&with(body)).expect_err(body);
        assert!(e.message.contains(message), "{body}: {e}");
        assert!(e.location.is_some(), "{body}: {e}");
    }
}
