#!/usr/bin/env python3
"""The viewer's interactive figures beside `voltex render`, interleaved in one run.

    xvfb-run -a -s "-screen 0 1280x1024x24" python3 scripts/viewer_orbit.py \
        --voltex build/voltex --scene assets/scenes/mri_brain.json --rounds 3

Each round runs `voltex render` of the scene at the window's size (its frame time) and then
`voltex view --script assets/viewer/orbit_5s.script --stats` (a 5-second scripted orbit at
60 mouse events a second). Prints the medians over the rounds as a Markdown table: draft
render and draft frame (render + present) times, the events that waited longer than one
draft frame, input-to-photon delays, the viewer's full-quality frame, and the time from the
last input to the full picture, with their ratios to render's frame time.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile


def run(cmd):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        sys.exit("failed: " + " ".join(cmd) + "\n" + r.stdout)
    return r.stdout


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--voltex", default=os.path.join(here, "..", "build", "voltex"))
    p.add_argument("--scene", default=os.path.join(here, "..", "assets", "scenes", "mri_brain.json"))
    p.add_argument("--script", default=os.path.join(here, "..", "assets", "viewer", "orbit_5s.script"))
    p.add_argument("--width", type=int, default=1024)
    p.add_argument("--height", type=int, default=768)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--ui", action="store_true", help="keep the UI overlay on during the orbit")
    a = p.parse_args()
    size = ["--width", str(a.width), "--height", str(a.height)]
    rows = {k: [] for k in ["render_frame", "draft", "draft_frame", "over", "events", "wait_max", "delay_median",
                            "delay_max", "full", "to_full", "draft_w", "drafts"]}
    with tempfile.TemporaryDirectory() as tmp:
        script = a.script
        if a.ui:
            script = os.path.join(tmp, "orbit_ui.script")
            with open(a.script) as f, open(script, "w") as g:
                g.write(f.read().replace("ui off", "ui on"))
        for i in range(a.rounds):
            rs = os.path.join(tmp, "render.json")
            run([a.voltex, "render", a.scene, *size, "-o", os.path.join(tmp, "r.png"), "--stats", rs])
            rows["render_frame"].append(json.load(open(rs))["times_ms"]["frame"])
            vs = os.path.join(tmp, "view.json")
            run([a.voltex, "view", a.scene, *size, "--script", script, "--stats", vs])
            v = json.load(open(vs))
            s = v["summary"]
            rows["draft"].append(s["draft_median_ms"])
            rows["draft_frame"].append(s["draft_frame_median_ms"])
            rows["over"].append(s["events_waiting_over_one_draft"])
            rows["events"].append(s["events"])
            rows["wait_max"].append(s["event_wait_max_ms"])
            rows["delay_median"].append(s["event_delay_median_ms"])
            rows["delay_max"].append(s["event_delay_max_ms"])
            rows["full"].append(s["full_median_ms"])
            rows["to_full"].append(s["last_input_to_full_ms"])
            drafts = [r for r in v["renders"] if r["quality"] == "draft"]
            rows["drafts"].append(len(drafts))
            rows["draft_w"].append(statistics.median(r["width"] for r in drafts))
            print(f"round {i + 1}: render {rows['render_frame'][-1]:.0f} ms, draft {s['draft_median_ms']:.0f} ms, "
                  f"full {s['full_median_ms']:.0f} ms, input to full {s['last_input_to_full_ms']:.0f} ms",
                  file=sys.stderr)
    m = {k: statistics.median(v) for k, v in rows.items()}
    r = m["render_frame"]
    print(f"| figure ({a.width}x{a.height}, {os.path.basename(a.scene)}, median of {a.rounds} rounds) | value |")
    print("|---|---:|")
    print(f"| `voltex render` frame | {r:,.0f} ms |")
    print(f"| draft render (median; {m['drafts']:.0f} drafts, {m['draft_w']:.0f} px wide) | {m['draft']:.0f} ms |")
    print(f"| draft frame, render + present (median) | {m['draft_frame']:.0f} ms |")
    print(f"| events waiting over one draft frame | {m['over']:.0f} of {m['events']:.0f} |")
    print(f"| longest wait of an event for its render | {m['wait_max']:.0f} ms |")
    print(f"| input to photon, median / max | {m['delay_median']:.0f} / {m['delay_max']:.0f} ms |")
    print(f"| viewer full-quality frame | {m['full']:,.0f} ms ({m['full'] / r:.2f}x render) |")
    print(f"| last input to the full picture | {m['to_full']:,.0f} ms ({m['to_full'] / r:.2f}x render) |")


if __name__ == "__main__":
    main()
