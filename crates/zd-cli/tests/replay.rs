//! `zd track --html` (docs/replay.md): the page's data holds every run's
//! frames, the robot and the obstacles (a moving one with its path); an
//! output over an input is refused. The page in a browser:
//! crates/zd-replay/browser-test (run by CI).

mod common;
use common::{repo, zd};

use serde_json::Value;

/// The JSON of the page's `#zd-data` element, unescaped as a browser reads it.
fn page_data(html: &str) -> Value {
    let open = "<script type=\"application/json\" id=\"zd-data\">";
    let at = html.find(open).expect("the data element") + open.len();
    let end = at + html[at..].find("</script>").unwrap();
    serde_json::from_str(&html[at..end]).expect("JSON")
}

#[test]
fn a_page_holds_the_runs_the_robot_and_a_moving_obstacle() {
    let dir = repo()
        .join("target")
        .join(format!("zd-replay-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let arm = include_str!("../../zd-control/tests/fixtures/capsule_arm.urdf");
    std::fs::write(dir.join("arm.urdf"), arm).unwrap();
    let scenario = dir.join("ball.toml");
    std::fs::write(
        &scenario,
        r#"urdf = "arm.urdf"
task = "position"
theta0 = [0.0, -0.4, 1.2]
tau = [0.002, 0.001]
duration = 2.0
algorithms = ["NI", "ZD-III"]
[path]
kind = "circle"
radius = 0.002
period = 2.0
[[obstacles]]
shape = "sphere"
name = "<b>ball</b>"
radius = 0.04
xyz = [0.662, -0.3, 0.254]
[obstacles.path]
kind = "line"
end = [0.662, 0.3, 0.254]
time = 2.0
"#,
    )
    .unwrap();
    let page = dir.join("ball.html");
    let out = zd(&[
        "track",
        scenario.to_str().unwrap(),
        "--html",
        page.to_str().unwrap(),
    ]);
    assert!(
        out.status.code().is_some_and(|c| c < 2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let html = std::fs::read_to_string(&page).unwrap();
    // The name is data: never markup in the page.
    assert!(!html.contains("<b>ball</b>"));
    let data = page_data(&html);
    assert_eq!(data["robot"]["kind"], "serial");
    assert_eq!(data["robot"]["joints"].as_array().unwrap().len(), 3);
    let runs = data["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4);
    // 2 s at 1 ms: 2001 instants kept whole; at 2 ms, 1001.
    let frames: Vec<usize> = runs
        .iter()
        .map(|r| r["t"].as_array().unwrap().len())
        .collect();
    assert_eq!(frames, [1001, 2001, 1001, 2001]);
    let ball = &data["obstacles"][0];
    assert_eq!(
        (ball["shape"].as_str(), ball["name"].as_str()),
        (Some("sphere"), Some("<b>ball</b>"))
    );
    let path = ball["path"]["xyz"].as_array().unwrap();
    assert_eq!(path.len(), 501);
    assert_eq!(path[0][1], -0.3);
    assert_eq!(path[500][1], 0.3);
    // An output over an input is refused before anything runs.
    let over = zd(&[
        "track",
        scenario.to_str().unwrap(),
        "--html",
        scenario.to_str().unwrap(),
    ]);
    assert_eq!(over.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&over.stderr).contains("is not a page's name"));
}

#[test]
fn a_run_that_ends_in_an_error_keeps_its_last_instant_and_says_why() {
    let dir = repo()
        .join("target")
        .join(format!("zd-replay-stop-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scenario = dir.join("stop.toml");
    let urdf = repo().join("crates/zd-kinematics/robots/planar5.urdf");
    // An unreachable clover: the joints pass ±pi and the error policy stops each run.
    let text = format!(
        "urdf = {:?}\ntask = \"planar\"\ntheta0 = [0.5, 0.5, 0.5, 0.5, 0.5]\ntau = 0.001\nduration = 5.0\n\
         algorithms = [\"ZD-III\", \"NI\"]\njoint_limits = \"error\"\n[path]\nkind = \"clover\"\nradius = 6.0\nperiod = 2.0\n",
        urdf.display().to_string()
    );
    std::fs::write(&scenario, text).unwrap();
    let page = dir.join("stop.html");
    let out = zd(&[
        "track",
        scenario.to_str().unwrap(),
        "--html",
        page.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let data = page_data(&std::fs::read_to_string(&page).unwrap());
    let last: Vec<f64> = data["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["t"].as_array().unwrap().last().unwrap().as_f64().unwrap())
        .collect();
    // Step 221 and step 159 are where they stopped: 220 and 158 the last instants run.
    assert_eq!(last, [0.22, 0.158]);
    let why = data["runs"][0]["warnings"][0].as_str().unwrap();
    assert!(why.contains("outside its limits"), "{why}");
    // A page's name must be one.
    let png = zd(&[
        "track",
        scenario.to_str().unwrap(),
        "--html",
        dir.join("x.png").to_str().unwrap(),
    ]);
    assert!(String::from_utf8_lossy(&png.stderr).contains("is not a page's name"));
}
