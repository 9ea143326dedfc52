#!/usr/bin/env python3
# scripts/cycles_speed_report.py OUT SCENE... -- the markdown tables of scripts/cycles_speed.sh's working folder
# (Python 3 standard library only). Per scene it reads timings.json and blender.log (scripts/cycles_speed.py),
# the `ltcir eval --json` files and ltcir_times.txt, and prints:
#   * Cycles' curve: sample count -> mean object PSNR against the reference, mean seconds per frame;
#   * per frame: ltcir's PSNR and seconds, the Cycles sample count with the same PSNR (piecewise linear in
#     log time between the measured counts; log sample count likewise), its seconds and the ratio;
#   * the converse: Cycles at 16 and 64 samples against ltcir.
# Seconds are per frame: Cycles = the fastest of the repeats of one bpy.ops.render.render() call (wall), with
# Cycles' own "Time:" of its "Finished" line beside it; ltcir = the fastest frames_seconds of the repeats
# (rendering only: the light fit, mesh load and BVH are once per run and listed apart).
import json
import math
import os
import re
import sys


def cycles_log_times(path):
    """{tag: (cycles_seconds, samples_done, samples_total)} from the begin/end markers in blender.log."""
    out, tag, t, smp = {}, None, None, None
    tre = re.compile(r"Time:(?:(\d+):)?(\d+):(\d+(?:\.\d+)?)")
    sre = re.compile(r"Sample (\d+)/(\d+)\s*$")
    with open(path, errors="replace") as f:
        for line in f:
            if line.startswith("cycles_speed: begin "):
                tag, t, smp = line[len("cycles_speed: begin "):].strip(), None, None
            elif line.startswith("cycles_speed: end ") and tag is not None:
                out[tag] = (t, smp[0] if smp else None, smp[1] if smp else None)
                tag = None
            elif tag is not None:
                m = sre.search(line)
                if m:
                    smp = (int(m.group(1)), int(m.group(2)))
                if "| Finished" in line:
                    m = tre.search(line)
                    if m:
                        h, mm, ss = m.groups()
                        t = (int(h) if h else 0) * 3600 + int(mm) * 60 + float(ss)
    return out


def psnrs(path):
    with open(path) as f:
        e = json.load(f)
    return [fr["object"]["psnr"] for fr in e["frames"]], e["mean"]["object"]["psnr"]


def match(curve, target):
    """curve: [(spp, seconds, psnr)] by spp. -> (spp, seconds, note): where psnr = target, linear in log time
    (and log spp) between neighbouring counts; below the first count: its values and '<'; above the last: '>'."""
    if target <= curve[0][2]:
        return curve[0][0], curve[0][1], "<"
    for (s0, t0, p0), (s1, t1, p1) in zip(curve, curve[1:]):
        if p0 <= target <= p1 and p1 > p0:
            u = (target - p0) / (p1 - p0)
            return (math.exp(math.log(s0) + u * (math.log(s1) - math.log(s0))),
                    math.exp(math.log(t0) + u * (math.log(t1) - math.log(t0))), "")
    return curve[-1][0], curve[-1][1], ">"


def gmean(xs):
    return math.exp(sum(math.log(x) for x in xs) / len(xs))


def load_timings(od):
    """The passes' timings merged: (first pass's header, per-frame list with per-spp fastest wall / CPU, all
    loads, Cycles' own fastest times keyed (frame index, spp))."""
    names = sorted(n for n in os.listdir(od) if re.match(r"timings(_r\d+)?\.json$", n))
    if not names:
        raise SystemExit("%s: no timings*.json" % od)
    passes = []
    for n in names:
        with open(os.path.join(od, n)) as f:
            tm = json.load(f)
        log = os.path.join(od, n.replace("timings", "blender").replace(".json", ".log"))
        passes.append((tm, cycles_log_times(log) if os.path.exists(log) else {}))
    head = passes[0][0]
    for tm, _ in passes:
        if tm["spp"] != head["spp"] or tm["frames"] != head["frames"]:
            raise SystemExit("%s: the passes differ in frames or sample counts" % od)
    frames, loads, own = [], [], {}
    for k, fr0 in enumerate(head["per_frame"]):
        e = {"index": fr0["index"], "sweep": []}
        refw = [tm["per_frame"][k].get("ref_wall_s") for tm, _ in passes if tm["per_frame"][k].get("ref_wall_s")]
        e["ref_wall_s"] = refw[0] if refw else None
        for j, s in enumerate(head["spp"]):
            walls, cpus = [], []
            for tm, logt in passes:
                sw = tm["per_frame"][k]["sweep"][j]
                walls += sw.get("walls_s", [sw["wall_s"]])
                cpus += sw.get("cpus_s", [])
                ld = sw["load1"]
                loads.extend(ld if isinstance(ld, list) else [ld])
                for r in range(tm.get("repeats", 1)):
                    v = logt.get("frame %d spp %d rep %d" % (fr0["index"], s, r))
                    if v is None:
                        continue
                    if v[1] is not None and not (v[1] == v[2] == s):
                        raise SystemExit("%s: frame %d: rendered %s/%s samples, asked %d"
                                         % (od, fr0["index"], v[1], v[2], s))
                    if v[0] is not None:
                        own.setdefault((fr0["index"], s), []).append(v[0])
            e["sweep"].append({"spp": s, "wall_s": min(walls), "cpu_s": min(cpus) if cpus else None,
                               "n": len(walls)})
        frames.append(e)
    return head, frames, loads, {k: min(v) for k, v in own.items()}, len(passes)


def report(out, scene):
    od = os.path.join(out, scene)
    tm, per_frame, loads, own_t, npass = load_timings(od)
    spps = tm["spp"]
    nfr = len(per_frame)
    cyc_psnr = {s: psnrs(os.path.join(od, "eval_spp%04d.json" % s)) for s in spps}
    wall = [[sw["wall_s"] for sw in e["sweep"]] for e in per_frame]
    cpu = [[sw["cpu_s"] for sw in e["sweep"]] for e in per_frame]
    own = [[own_t.get((e["index"], s)) for s in spps] for e in per_frame]
    nren = per_frame[0]["sweep"][0]["n"]
    # ltcir
    lt, cpu4 = {}, {}
    with open(os.path.join(od, "ltcir_times.txt")) as f:
        for line in f:
            w = line.split()
            d = dict(zip(w[0::2], w[1::2]))
            row = (float(d["frames_seconds"]), float(d["fit_seconds"]), float(d["process_seconds"]),
                   float(d["load"]), float(d.get("process_cpu_seconds", "nan")))
            if d["workers"] == "1x4":  # the frame 4 times, 1 worker
                cpu4.setdefault(int(d["frame"]), []).append(row)
            else:
                lt.setdefault((int(d["frame"]), int(d["workers"])), []).append(row)
    # ltcir's CPU seconds of one frame: (the 4-copy run's process CPU - the 1-frame run's) / 3, fastest of each
    lt_cpu = {}
    for k, rows in cpu4.items():
        if (k, 1) in lt:
            lt_cpu[k] = (min(x[4] for x in rows) - min(x[4] for x in lt[(k, 1)])) / 3.0
    workers = sorted({k[1] for k in lt})
    wmax = workers[-1]
    lt_psnr, lt_mean = psnrs(os.path.join(od, "eval_ltcir.json"))
    ref_ds, ref_ds_mean = psnrs(os.path.join(od, "eval_ref_vs_dataset.json"))
    ltds, ltds_mean = psnrs(os.path.join(od, "eval_ltcir_vs_dataset.json"))
    ltl = [x[3] for v in lt.values() for x in v]
    print("### %s, %s split, %s (bounces %s, shadows %s), frames %s\n"
          % (scene, tm["split"], tm["env"], tm["bounces"], tm["shadows"],
             ", ".join(str(x) for x in tm["frames"])))
    print("Blender %s, Cycles CPU, %d threads; reference %d spp (seed %d), sweep seed %d, fastest of %d renders "
          "(%d passes); "
          "load average (1 min) %.1f–%.1f during the Cycles sweep, %.1f–%.1f during ltcir. Set-up check: the "
          "%d-spp references against the dataset's own 256-spp frames: %.2f dB object PSNR (mean; %s); "
          "ltcir against the dataset frames: %.2f dB.\n"
          % (tm["blender"], tm["threads"], tm["ref_spp"], tm["ref_seed"], tm["seed"], nren, npass,
             min(loads), max(loads), min(ltl), max(ltl), tm["ref_spp"], ref_ds_mean,
             " / ".join("%.1f" % x for x in ref_ds), ltds_mean))
    print("Cycles: object PSNR against the %d-spp reference and seconds per frame (mean over the frames)\n"
          % tm["ref_spp"])
    print("| spp | object PSNR (dB) | min – max over frames | s / frame (wall) | s / frame (Cycles' Time) "
          "| CPU s / frame |")
    print("| ---: | ---: | ---: | ---: | ---: | ---: |")

    def avg(xs):
        xs = [x for x in xs if x is not None]
        return "%.3f" % (sum(xs) / len(xs)) if xs else "—"

    for j, s in enumerate(spps):
        p, pm = cyc_psnr[s]
        print("| %d | %.2f | %.2f – %.2f | %s | %s | %s |" % (s, pm, min(p), max(p), avg([r[j] for r in wall]),
                                                            avg([r[j] for r in own]), avg([r[j] for r in cpu])))
    refw = [e["ref_wall_s"] for e in per_frame if e.get("ref_wall_s")]
    if refw:
        print("| %d (reference) | — | — | %s | — | — |" % (tm["ref_spp"], avg(refw)))
    print("\nOnce per Blender run (not in the table): the first, warm-up render %.2f s (kernels, scene export, BVH, "
          "images)." % tm["warmup_wall_s"])
    print("\nltcir (LTC, adaptive light, shadows %s): seconds per frame, rendering only (fastest of the repeats); "
          "the light fit (%.3f s) and the whole process (load, fit, BVH, render, write: %.3f s wall, %.3f s CPU "
          "for one frame with %d workers) are once per run\n"
          % (tm["shadows"], min(x[1] for v in lt.values() for x in v),
             min(x[2] for k, v in lt.items() if k[1] == wmax for x in v),
             min(x[4] for k, v in lt.items() if k[1] == wmax for x in v), wmax))
    hdr = "| frame | ltcir PSNR (dB) | " + " | ".join("ltcir s (%d w)" % w for w in workers)
    hdr += " | Cycles spp to match | Cycles s | ratio Cycles / ltcir (%d w) |" % wmax
    have_cpu = bool(lt_cpu) and all(c is not None for r in cpu for c in r)
    if have_cpu:
        hdr += " ltcir CPU s | Cycles CPU s | CPU ratio |"
    print(hdr)
    print("| ---: " * (4 + len(workers) + (3 if have_cpu else 0)) + "| ---: |")
    cratios, csum_c, csum_l = [], 0.0, 0.0
    ratios, sum_c, sum_l, notes = [], 0.0, 0.0, set()
    conv = {16: [], 64: []}
    for k, fr in enumerate(per_frame):
        curve = [(s, wall[k][j], cyc_psnr[s][0][k]) for j, s in enumerate(spps)]
        ms, mt, note = match(curve, lt_psnr[k])
        tl = {w: min(x[0] for x in lt[(k, w)]) for w in workers}
        ratio = mt / tl[wmax]
        ratios.append(ratio)
        sum_c += mt
        sum_l += tl[wmax]
        notes.add(note)
        for c in conv:
            if c in spps:
                j = spps.index(c)
                conv[c].append((wall[k][j], cyc_psnr[c][0][k], tl[wmax], lt_psnr[k]))
        mark = {"<": "≤ ", ">": "> ", "": ""}[note]
        line = "| %d | %.2f | %s | %s%.0f | %.3f | %s%.2f |" % (
            fr["index"], lt_psnr[k], " | ".join("%.3f" % tl[w] for w in workers), mark, ms, mt, mark, ratio)
        if have_cpu:
            _, mc, _ = match([(s, cpu[k][j], cyc_psnr[s][0][k]) for j, s in enumerate(spps)], lt_psnr[k])
            lc = lt_cpu[k]
            cratios.append(mc / lc)
            csum_c += mc
            csum_l += lc
            line += " %.3f | %.3f | %s%.2f |" % (lc, mc, mark, mc / lc)
        print(line)
    line = "| mean | %.2f | %s | | %.3f | %.2f (geometric mean); %.2f (Σ Cycles s / Σ ltcir s) |" % (
        lt_mean, " | ".join("%.3f" % (sum(min(x[0] for x in lt[(k, w)]) for k in range(nfr)) / nfr)
                            for w in workers), sum_c / nfr, gmean(ratios), sum_c / sum_l)
    if have_cpu:
        line += " %.3f | %.3f | %.2f (geometric mean); %.2f (Σ / Σ) |" % (
            csum_l / nfr, csum_c / nfr, gmean(cratios), csum_c / csum_l)
    print(line)
    if have_cpu:
        print("\nCPU s: CPU time (user + system, every thread) — Cycles' of the render call, matched like the wall "
              "time; ltcir's from a 1-worker run of the frame 4 times less a run of it once, over 3. It does not "
              "count the time a thread waits for a core, so it depends less on the other jobs on the machine.")
    if "<" in notes:
        print("\n≤: ltcir's PSNR is below Cycles' at %d spp on that frame; the ratio is taken at %d spp (an upper "
              "bound on the true ratio)." % (spps[0], spps[0]))
    if ">" in notes:
        print("\n>: ltcir's PSNR is above Cycles' at %d spp on that frame; the ratio at %d spp is a lower bound."
              % (spps[-1], spps[-1]))
    for c, rows in conv.items():
        if rows:
            print("\nCycles at %d spp: %.3f s / frame (%.2fx ltcir's %.3f s), %.2f dB against ltcir's %.2f dB."
                  % (c, sum(r[0] for r in rows) / len(rows), sum(r[0] for r in rows) / sum(r[2] for r in rows),
                     sum(r[2] for r in rows) / len(rows), sum(r[1] for r in rows) / len(rows),
                     sum(r[3] for r in rows) / len(rows)))
    print()
    return ratios, sum_c, sum_l, cratios, csum_c, csum_l


def main():
    out = sys.argv[1]
    allr, sc, sl, allc, cc, cl = [], 0.0, 0.0, [], 0.0, 0.0
    mach = os.path.join(out, "machine.txt")
    if os.path.exists(mach):
        print("```\n" + open(mach).read().rstrip() + "\n```\n")
    for s in sys.argv[2:]:
        r, c, l, rc, c2, l2 = report(out, s)
        allr += r
        sc += c
        sl += l
        allc += rc
        cc += c2
        cl += l2
    if len(sys.argv) > 3:
        print("Overall, %d frames: wall-time ratio %.2f (geometric mean of the frames), %.2f (Σ Cycles s / Σ ltcir s)"
              % (len(allr), gmean(allr), sc / sl) +
              ("; CPU-time ratio %.2f (geometric mean), %.2f (Σ / Σ)." % (gmean(allc), cc / cl)
               if allc and len(allc) == len(allr) else "."))


main()
