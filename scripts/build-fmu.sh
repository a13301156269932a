#!/usr/bin/env bash
# Builds the plant in release and packs the FMI 2.0 Co-Simulation FMU
# target/fmu/agv_plant.fmu: modelDescription.xml, binaries/linux64/agv_plant.so and
# documentation/index.html (generated from the model description). Works from any
# directory; prints the path of the .fmu on the last line of stdout.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

case "$(uname -s)-$(uname -m)" in
    Linux-x86_64) platform=linux64 ;;
    *) echo "build-fmu.sh: only linux64 (Linux x86_64) binaries are packed, not $(uname -s)-$(uname -m)" >&2; exit 1 ;;
esac

cargo build --release -p fmu-plant >&2

target_dir="$(cargo metadata --format-version 1 --no-deps \
    | python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')"

python3 - "$root/modelDescription/modelDescription.xml" "$target_dir" "$platform" <<'PY'
"""Pack the .fmu (zip) from the model description and the release library."""
import html
import os
import sys
import xml.etree.ElementTree as ET
import zipfile

xml_path, target_dir, platform = sys.argv[1:4]
root = ET.parse(xml_path).getroot()
model_id = root.find("CoSimulation").get("modelIdentifier")
library = os.path.join(target_dir, "release", f"lib{model_id}.so")
if not os.path.isfile(library):
    sys.exit(f"build-fmu.sh: {library} not found after cargo build")

def rows(causality):
    out = []
    for sv in root.iter("ScalarVariable"):
        if sv.get("causality") != causality:
            continue
        ty = next(iter(sv))
        out.append("<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>".format(
            html.escape(sv.get("name")), sv.get("valueReference"), ty.tag, html.escape(ty.get("unit", "")),
            html.escape(ty.get("start", "")), html.escape(sv.get("description", ""))))
    return "\n".join(out)

def table(causality):
    return ("<table><tr><th>name</th><th>vr</th><th>type</th><th>unit</th><th>start</th><th>description</th></tr>\n"
            + rows(causality) + "\n</table>")

page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(root.get("modelName"))}</title>
<style>body{{font-family:sans-serif;max-width:70em;margin:auto}} table{{border-collapse:collapse}}
td,th{{border:1px solid #ccc;padding:2px 6px;text-align:left}}</style></head><body>
<h1>{html.escape(root.get("modelName"))}</h1>
<p>{html.escape(root.get("description", ""))}.
FMI 2.0 Co-Simulation, model identifier <code>{model_id}</code>, GUID <code>{html.escape(root.get("guid"))}</code>.
SI units throughout; angles in rad (display unit deg).</p>
<h2>Longitudinal modes</h2>
<p>The Boolean parameter <code>use_powertrain</code> selects how the truck is driven:</p>
<ul>
<li><code>true</code> (default, thesis Ch. 6-7): the inputs <code>throttle</code> and <code>brake</code> (0..1)
drive the diesel powertrain (engine map, turbo lag, torque converter, automatic transmission, driveshaft,
differential) and the hydraulic brake; <code>drive_torque</code> is ignored.</li>
<li><code>false</code> (thesis Ch. 3 and 5): <code>drive_torque</code> is the total wheel torque, split evenly
to the four wheels; <code>throttle</code> and <code>brake</code> are ignored.</li>
</ul>
<p>Inputs are held constant over each communication step (no input interpolation). The FMU supports
variable communication steps, getting, setting and serializing its state.</p>
<h2>Inputs</h2>
{table("input")}
<h2>Outputs</h2>
{table("output")}
<h2>Parameters</h2>
<p>Every physical parameter is an FMI parameter, settable before initialization (fixed variability).
The start values are the nominal vehicle; the source of each value, or the reason for it, is documented
with the parameter in the plant's source (<code>fmu-plant/src/params.rs</code>).</p>
{table("parameter")}
</body></html>
"""

out_dir = os.path.join(target_dir, "fmu")
os.makedirs(out_dir, exist_ok=True)
fmu = os.path.join(out_dir, f"{model_id}.fmu")
tmp = f"{fmu}.{os.getpid()}.tmp"  # one per builder: parallel runs (ch5-robustness.sh) each replace atomically
with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
    z.write(xml_path, "modelDescription.xml")
    z.write(library, f"binaries/{platform}/{model_id}.so")
    z.writestr("documentation/index.html", page)
os.replace(tmp, fmu)
print(fmu)
PY
