//! `--live`: a race served on the Foxglove WebSocket protocol as it runs, watched by a client
//! that connects, subscribes, receives states, the scene and transforms, and leaves mid-race.

mod common;

use std::collections::HashMap;
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::Instant;

use common::*;
use tungstenite::Message;
use tungstenite::client::IntoClientRequest;

/// The state digest a race prints in its last line.
fn digest(stdout: &str) -> String {
    stdout
        .split("state digest ")
        .nth(1)
        .and_then(|rest| rest.split_whitespace().next())
        .unwrap_or_else(|| panic!("no digest in {stdout}"))
        .to_owned()
}

/// Starts `carsim` with `args` and `--live 0`, and returns it with the port it names.
fn serve(
    args: &[&str],
    speed: &str,
) -> (
    std::process::Child,
    BufReader<std::process::ChildStderr>,
    u16,
    String,
) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_carsim"))
        .args(args)
        .args(["--live", "0", "--live-speed", speed])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    let port: u16 = loop {
        line.clear();
        assert!(stderr.read_line(&mut line).unwrap() > 0, "no live line");
        if let Some(rest) = line.split("ws://127.0.0.1:").nth(1) {
            break rest.split_whitespace().next().unwrap().parse().unwrap();
        }
    };
    assert_ne!(port, 0, "the port picked is named: {line}");
    (child, stderr, port, line)
}

/// Connects offering `subprotocols` and returns the socket and the subprotocol answered.
fn connect(
    port: u16,
    subprotocols: &str,
) -> Result<
    (
        tungstenite::WebSocket<tungstenite::stream::MaybeTlsStream<std::net::TcpStream>>,
        String,
    ),
    tungstenite::Error,
> {
    let mut request = format!("ws://127.0.0.1:{port}")
        .into_client_request()
        .unwrap();
    request
        .headers_mut()
        .insert("Sec-WebSocket-Protocol", subprotocols.parse().unwrap());
    let (socket, response) = tungstenite::connect(request)?;
    let answered = response.headers()["Sec-WebSocket-Protocol"]
        .to_str()
        .unwrap()
        .to_owned();
    Ok((socket, answered))
}

#[test]
fn a_live_race_is_watched_by_a_client_that_leaves_without_harming_it() {
    let args = ["race", "--track", "oval", "--laps", "1", "--opponents", "1"];
    let alone = ok(&carsim(&args));
    let started = Instant::now();
    let (child, _stderr, port, line) = serve(&args, "20");
    assert!(
        line.contains("20× real time") && line.contains("Foxglove"),
        "{line}"
    );
    let (mut socket, answered) = connect(port, "foxglove.sdk.v1").unwrap();
    assert_eq!(answered, "foxglove.sdk.v1");

    // The server introduces itself and advertises its channels.
    let mut channels: HashMap<String, (u64, String)> = HashMap::new();
    // Two cars' states, the events, the scene, the transforms and the log.
    while channels.len() < 6 {
        let Message::Text(text) = socket.read().unwrap() else {
            continue;
        };
        let json: serde_json::Value = serde_json::from_str(&text).unwrap();
        if json["op"] == "advertise" {
            for c in json["channels"].as_array().unwrap() {
                let topic = c["topic"].as_str().unwrap().to_owned();
                let schema = c["schemaName"].as_str().unwrap().to_owned();
                if topic.ends_with("/state") {
                    // The same protobuf channels as a recording.
                    assert_eq!(c["encoding"], "protobuf", "{c}");
                    assert_eq!(c["schemaEncoding"], "protobuf", "{c}");
                }
                channels.insert(topic, (c["id"].as_u64().unwrap(), schema));
            }
        }
    }
    assert_eq!(channels["/car/0/state"].1, "carsim.CarState");
    assert_eq!(channels["/events"].1, "carsim.Event");
    assert_eq!(channels["/scene"].1, "foxglove.SceneUpdate");
    assert_eq!(channels["/tf"].1, "foxglove.FrameTransform");
    assert_eq!(channels["/log"].1, "foxglove.Log");
    let wanted = ["/car/0/state", "/car/1/state", "/scene", "/tf"];
    let subscriptions: Vec<serde_json::Value> = wanted
        .iter()
        .enumerate()
        .map(|(k, topic)| serde_json::json!({ "id": k, "channelId": channels[*topic].0 }))
        .collect();
    let subscribe = serde_json::json!({ "op": "subscribe", "subscriptions": subscriptions });
    socket
        .send(Message::Text(subscribe.to_string().into()))
        .unwrap();

    // Binary message data: opcode 1, subscription id, log time, then the message.
    let mut received = [0usize; 4];
    let mut last_step = [0u64; 2];
    let mut scene_bytes = 0;
    while received[0] < 300 || received[2] == 0 || received[3] < 50 {
        let Message::Binary(data) = socket.read().unwrap() else {
            continue;
        };
        assert_eq!(data[0], 1, "message data");
        let subscription = u32::from_le_bytes(data[1..5].try_into().unwrap()) as usize;
        let payload = &data[13..];
        received[subscription] += 1;
        match subscription {
            0 | 1 => {
                let state = carsim_telemetry::CarStateMessage::read_protobuf(payload).unwrap();
                assert!(state.step > last_step[subscription], "states in order");
                last_step[subscription] = state.step;
                assert!(state.speed.is_finite() && (-1..=6).contains(&state.gear));
            }
            2 => scene_bytes = payload.len(),
            _ => assert!(payload.len() > 50),
        }
    }
    assert!(
        scene_bytes > 100_000,
        "the track's meshes: {scene_bytes} bytes"
    );
    assert!(received[1] > 0, "car 1's states");
    // Leaving mid-race harms nothing: the race runs on to its finish, to the same last bit.
    socket.close(None).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert_eq!(digest(&stdout), digest(&alone));
    // Paced at 20× real time: a race of about 50 s takes at least 2.5 s.
    let raced: f64 = alone
        .split(" s of racing")
        .next()
        .and_then(|s| s.rsplit('\n').next())
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or_else(|| panic!("no race time in {alone}"));
    assert!(
        started.elapsed().as_secs_f64() >= 0.95 * raced / 20.0,
        "{raced} s of racing went by in {:?}",
        started.elapsed()
    );
}

#[test]
fn a_port_in_use_is_named() {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port().to_string();
    let out = cli("race --laps 1 --live").arg(&port).run();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains(&format!("cannot serve the race live on 127.0.0.1:{port}")),
        "{err}"
    );
    let out = cli("race --laps 1 --live-speed 2").run();
    assert_eq!(out.status.code(), Some(2), "--live-speed needs --live");
    let out = cli("race --laps 1 --live 0 --live-speed 0").run();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--live-speed 0 is out of range"));
}

#[test]
fn clients_offering_the_protocols_first_name_are_served_too() {
    // Older Foxglove apps and Lichtblick offer `foxglove.websocket.v1`, the same protocol.
    let args = ["race", "--track", "oval", "--laps", "1", "--opponents", "1"];
    let (mut child, _stderr, port, _) = serve(&args, "1");
    let (mut socket, answered) = connect(port, "foxglove.websocket.v1").unwrap();
    assert_eq!(answered, "foxglove.websocket.v1");
    let mut ops = Vec::new();
    while ops.len() < 2 {
        if let Message::Text(text) = socket.read().unwrap() {
            let json: serde_json::Value = serde_json::from_str(&text).unwrap();
            ops.push(json["op"].as_str().unwrap().to_owned());
        }
    }
    assert_eq!(ops, ["serverInfo", "advertise"]);
    // Offering both names gets today's; offering neither is refused.
    let (_both, answered) = connect(port, "foxglove.websocket.v1, foxglove.sdk.v1").unwrap();
    assert_eq!(answered, "foxglove.sdk.v1");
    match connect(port, "chat") {
        Err(tungstenite::Error::Http(response)) => assert_eq!(response.status(), 400),
        other => panic!(
            "a client offering no Foxglove subprotocol: {:?}",
            other.map(|o| o.1)
        ),
    }
    child.kill().unwrap();
    child.wait().unwrap();
}
