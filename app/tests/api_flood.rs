//! Floods: 10 000 requests from one client are rate-limited while a ticker standing in for
//! the sim keeps draining commands at its own rate (it never stalls), and concurrent
//! clients together never get more gifts accepted than the object cap allows.

mod api_support;

use std::time::{Duration, Instant};

use api_support::{KeepAlive, Rig, unlimited};
use pliant_app::api::ApiConfig;

/// The sim ticks every 5 ms; a gap this long would mean the API made it wait. Generous,
/// because CI shares two cores between this test, the server and the compiler.
const MAX_TICK_GAP: Duration = Duration::from_millis(250);

/// Sends `count` throws on `connections` keep-alive connections in parallel; returns
/// (status counts by code, sum of `accepted`).
fn flood(rig: &Rig, connections: usize, count: usize, body: &str) -> (Vec<(u16, usize)>, u64) {
    let addr = rig.http();
    let per_connection = count / connections;
    let deadline = Instant::now() + Duration::from_secs(120);
    let workers: Vec<_> = (0..connections)
        .map(|n| {
            let body = body.to_owned();
            std::thread::Builder::new()
                .name(format!("flood-{n}"))
                .spawn(move || {
                    let mut client = KeepAlive::connect(addr);
                    let mut statuses = std::collections::BTreeMap::<u16, usize>::new();
                    let mut accepted = 0u64;
                    for _ in 0..per_connection {
                        if Instant::now() > deadline {
                            break;
                        }
                        let response = match client.post_json("/api/throw", &body) {
                            Ok(response) => response,
                            // The server may close a keep-alive connection: reconnect.
                            Err(_) => {
                                client = KeepAlive::connect(addr);
                                client.post_json("/api/throw", &body).expect("a response")
                            }
                        };
                        *statuses.entry(response.status).or_default() += 1;
                        if response.status == 202 {
                            accepted += response.json()["accepted"].as_u64().expect("accepted");
                        } else {
                            assert_eq!(response.status, 429, "{:?}", response.json());
                            assert!(response.json()["retry_after_s"].as_f64().is_some());
                        }
                    }
                    (statuses, accepted)
                })
                .expect("spawn flood thread")
        })
        .collect();
    let mut statuses = std::collections::BTreeMap::<u16, usize>::new();
    let mut accepted = 0;
    for worker in workers {
        let (s, a) = worker.join().expect("flood thread");
        for (code, n) in s {
            *statuses.entry(code).or_default() += n;
        }
        accepted += a;
    }
    (statuses.into_iter().collect(), accepted)
}

#[test]
fn ten_thousand_requests_from_one_client_are_rate_limited_and_the_sim_keeps_ticking() {
    const CAP: u32 = 30;
    // The default limits: the point is that they work out of the box.
    let rig = Rig::start(ApiConfig::ephemeral(), CAP);
    let started = Instant::now();
    let (statuses, accepted) = flood(&rig, 2, 10_000, r#"{"item": "box", "count": 5}"#);
    let elapsed = started.elapsed();
    std::thread::sleep(Duration::from_millis(50));
    let objects = *rig.sim.objects.lock().expect("lock");
    let report = rig.sim.stop();
    let total: usize = statuses.iter().map(|(_, n)| n).sum();
    let limited = statuses
        .iter()
        .find(|(code, _)| *code == 429)
        .map_or(0, |(_, n)| *n);
    eprintln!(
        "flood: {total} requests in {elapsed:?}, statuses {statuses:?}, accepted {accepted}, \
         sim {} ticks, max gap {:?}, max objects {}",
        report.ticks, report.max_gap, report.max_objects
    );
    assert_eq!(total, 10_000);
    // The default request budget is a burst of 100 plus 50/s, commands 10 plus 5/s: nearly
    // everything is refused.
    assert!(limited >= 9_000, "only {limited} refused");
    // The first burst of commands asks for 50 gifts: the cap binds, exactly.
    assert_eq!(
        accepted,
        u64::from(CAP),
        "accepted {accepted} with cap {CAP}"
    );
    assert!(report.max_objects <= CAP);
    assert_eq!(
        u64::from(objects),
        accepted,
        "everything accepted reached the sim"
    );
    assert!(report.ticks > 0);
    assert!(
        report.max_gap < MAX_TICK_GAP,
        "the sim stalled for {:?}",
        report.max_gap
    );
}

#[test]
fn concurrent_clients_never_push_past_the_object_cap() {
    const CAP: u32 = 40;
    let rig = Rig::start(unlimited(), CAP);
    let (statuses, accepted) = flood(&rig, 4, 2_000, r#"{"item": "ball", "count": 3}"#);
    std::thread::sleep(Duration::from_millis(50));
    let report = rig.sim.stop();
    eprintln!(
        "cap flood: statuses {statuses:?}, accepted {accepted}, max objects {}, max gap {:?}",
        report.max_objects, report.max_gap
    );
    assert_eq!(statuses, vec![(202, 2_000)]);
    // Nothing despawns in the fake sim, so the cap is reached exactly and never passed.
    assert_eq!(accepted, u64::from(CAP));
    assert_eq!(report.gifts_received, u64::from(CAP));
    assert!(report.max_objects <= CAP);
    assert!(
        report.max_gap < MAX_TICK_GAP,
        "the sim stalled for {:?}",
        report.max_gap
    );
}
