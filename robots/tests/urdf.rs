//! URDF loading: the tree checked, meshes resolved through `package://`, clear errors.

use migu_robots::{MissingMesh, RobotError, Shape, UrdfOptions, load_urdf, parse_urdf};

fn urdf(body: &str) -> String {
    format!("<?xml version=\"1.0\"?>\n<robot name=\"r\">\n{body}\n</robot>")
}

const TWO_LINKS: &str = r#"<link name="a"/><link name="b"/>"#;

fn joint(name: &str, kind: &str, parent: &str, child: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
    )
}

fn error(text: &str) -> String {
    parse_urdf("r.urdf", text, &UrdfOptions::default())
        .unwrap_err()
        .to_string()
}

#[test]
fn missing_parent_or_child_link() {
    let e = error(&urdf(&format!(
        "{TWO_LINKS}{}",
        joint("j", "revolute", "zz", "b")
    )));
    assert_eq!(e, "r.urdf: joint `j`: parent link `zz` is not defined");
    let e = error(&urdf(&format!(
        "{TWO_LINKS}{}",
        joint("j", "revolute", "a", "qq")
    )));
    assert_eq!(e, "r.urdf: joint `j`: child link `qq` is not defined");
}

#[test]
fn cycle_and_two_roots() {
    let e = error(&urdf(&format!(
        "{TWO_LINKS}{}{}",
        joint("j1", "fixed", "a", "b"),
        joint("j2", "fixed", "b", "a")
    )));
    assert!(e.contains("cycle"), "{e}");
    let e = error(&urdf(
        r#"<link name="a"/><link name="b"/><link name="c"/><joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>"#,
    ));
    assert_eq!(
        e,
        "r.urdf: the tree has 2 roots (a, c); a URDF has exactly one"
    );
}

#[test]
fn unknown_joint_type() {
    let e = error(&urdf(&format!(
        "{TWO_LINKS}{}",
        joint("j", "hinge", "a", "b")
    )));
    assert!(e.starts_with("r.urdf: "), "{e}");
    assert!(
        e.to_lowercase().contains("hinge") || e.contains("variant"),
        "{e}"
    );
    let e = error(&urdf(&format!(
        "{TWO_LINKS}{}",
        joint("j", "floating", "a", "b")
    )));
    assert!(e.contains("joint type `Floating` is not supported"), "{e}");
}

#[test]
fn not_xml() {
    let e = error("<robot name=\"r\"><link name=\"a\">");
    assert!(e.starts_with("r.urdf: "), "{e}");
}

fn mesh_robot(filename: &str) -> String {
    urdf(&format!(
        r#"<link name="a"><collision><geometry><mesh filename="{filename}" scale="2 2 2"/></geometry></collision></link>"#
    ))
}

#[test]
fn missing_mesh_is_an_error_or_a_warning() {
    let text = mesh_robot("package://pkg/meshes/none.stl");
    let e = error(&text);
    assert_eq!(
        e,
        "r.urdf: link `a`: mesh `package://pkg/meshes/none.stl`: the file is not there"
    );
    let opts = UrdfOptions {
        missing_mesh: MissingMesh::Warn,
        ..UrdfOptions::default()
    };
    let model = parse_urdf("r.urdf", &text, &opts).unwrap();
    assert_eq!(model.warnings.len(), 1);
    assert!(model.links[0].collisions.is_empty());
}

#[test]
fn stl_and_obj_meshes_load_through_package_paths() {
    let dir = std::env::temp_dir().join(format!("migu-urdf-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("pkg/meshes")).unwrap();
    std::fs::write(
        dir.join("pkg/meshes/tri.stl"),
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("pkg/meshes/quad.obj"),
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n",
    )
    .unwrap();
    let opts = UrdfOptions {
        package_dir: Some(dir.clone()),
        ..UrdfOptions::default()
    };
    for (file, triangles) in [("tri.stl", 1), ("quad.obj", 2)] {
        let model = parse_urdf(
            "r.urdf",
            &mesh_robot(&format!("package://pkg/meshes/{file}")),
            &opts,
        )
        .unwrap();
        match &model.links[0].collisions[0].shape {
            Shape::Mesh {
                vertices,
                triangles: t,
                ..
            } => {
                assert_eq!(t.len(), triangles, "{file}");
                assert!(
                    vertices.iter().any(|v| (v.x - 2.0).abs() < 1e-9),
                    "scale applied"
                );
            }
            other => panic!("{other:?}"),
        }
    }
    std::fs::write(dir.join("pkg/meshes/bad.stl"), "this is not an stl").unwrap();
    let e = parse_urdf("r.urdf", &mesh_robot("package://pkg/meshes/bad.stl"), &opts).unwrap_err();
    assert!(matches!(e, RobotError::Mesh { .. }), "{e}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn shipped_fetch_file_loads_from_disk_too() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fetch/fetch.urdf");
    let model = load_urdf(&path, &UrdfOptions::default()).unwrap();
    assert_eq!(model.links.len(), 26);
    assert_eq!(model.links[model.root].name, "base_link");
    assert!(model.warnings.is_empty());
}

#[test]
fn mimic_joints_follow_their_source() {
    let text = urdf(
        r#"<link name="a"/><link name="b"/><link name="c"/>
        <joint name="drive" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="1 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
        <joint name="follower" type="prismatic"><parent link="a"/><child link="c"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/>
          <mimic joint="drive" multiplier="-2" offset="0.1"/></joint>"#,
    );
    let model = parse_urdf("r.urdf", &text, &UrdfOptions::default()).unwrap();
    let values = [("drive".to_string(), 0.3)].into_iter().collect();
    let poses = migu_robots::poses_by_link(&model, &values).unwrap();
    assert!((poses["b"][0] - 0.3).abs() < 1e-12);
    assert!(
        (poses["c"][1] - (-2.0 * 0.3 + 0.1)).abs() < 1e-12,
        "{:?}",
        poses["c"]
    );
    assert!(!model.joints[model.joint("follower").unwrap()].is_variable());
    let bad = text.replace("joint=\"drive\" multiplier", "joint=\"nothing\" multiplier");
    assert_eq!(
        error(&bad),
        "r.urdf: joint `follower` mimics `nothing`, which is not defined"
    );
}
