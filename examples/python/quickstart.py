"""aerofdi from Python, start to end: simulate flights, fit the sensor models, run the
fault-injection campaigns, plot the fault isolation percentage (FIP) against the amplitude and
monitor a flight with an injected fault.

    pip install ./crates/aerofdi-py matplotlib
    python examples/python/quickstart.py [OUT_DIR]

It runs in about a minute on 2 cores and writes OUT_DIR/fip-alpha.png and OUT_DIR/report/.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import pandas as pd  # noqa: E402

import aerofdi  # noqa: E402

out = Path(sys.argv[1] if len(sys.argv) > 1 else "aerofdi-quickstart")

# 1. The built-in data set: 9 simulated flights of a light aircraft, 5 for training.
data = aerofdi.simulate(out / "data", seed=1, flights=9, train=5)
print(data["files"])

# 2. Identify the sensor models (stepwise regression, validation-chosen size, calibration).
model = aerofdi.fit(data["config"], data["train"], data["validate"])
model.save(out / "model.json")
print("sensors:", model.sensors)

# 3. Fault-injection campaigns on the validation flights, for three sensors.
ev = aerofdi.evaluate(model, data["validate"], sensors=["alpha", "beta", "tas"], amplitudes=21)
print(ev.endtoend.head())
ev.write(out / "report")

# 4. FIP against the amplitude for faults on the angle of attack, four methods.
alpha = ev.offline[ev.offline.sensor == "alpha"]
fig, ax = plt.subplots(figsize=(6, 4))
for method, points in alpha.groupby("method"):
    ax.plot(points.amplitude, points.fip_percent, marker="o", ms=3, label=method)
ax.set_xlabel("fault amplitude on alpha (deg)")
ax.set_ylabel("FIP (%)")
ax.legend()
fig.tight_layout()
fig.savefig(out / "fip-alpha.png", dpi=120)

# 5. A +2 deg step on alpha from the middle of a validation flight, and the online monitor.
flight = data["validate"][0]
clean = pd.read_csv(flight, float_precision="round_trip")
at = float(clean.time_s.iloc[len(clean) // 2])
faulty = aerofdi.inject(clean, "alpha", 2.0, at=at)
events = model.monitor("rbe-tr").run(faulty)
print(f"fault injected at t = {at} s; the monitor's events:")
print(events.to_string(index=False))
declared = events[events.kind == "declared"]
if len(declared):
    first = declared.iloc[0]
    print(f"declared {first.sensor} at t = {first.time} s ({first.time - at:.1f} s after onset), "
          f"amplitude {first.amplitude:+.2f}")
print(f"wrote {out / 'fip-alpha.png'} and {out / 'report' / 'report.html'}")
