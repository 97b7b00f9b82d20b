#!/usr/bin/env python3
"""hdm batch against the real services (docs/batch.md), run by CTest with its fixtures
(tests/CMakeLists.txt, tests/batch_services.sh):

  services_test.py postgres   two hdm batch processes ("two machines", two workers each) share one
                              PostgreSQL catalog: every trial is claimed once, a corrupt file is
                              recorded as failed with its error, a rerun skips everything, and the
                              figures equal a single hdm analyze of the same trial.
  services_test.py slurm      the issue's 20-trial batch (the shared data, synthetic walks and runs
                              with noise, two corrupt files) as a 4-task Slurm job array against
                              PostgreSQL; then a 2-task array with per-shard SQLite catalogs and the
                              dependent merge job.

A service that is not up fails the test (the fixture failed); nothing skips.
"""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

HDM = os.environ["HDM_EXECUTABLE"]
BUILD = os.environ["HDM_BUILD_DIR"]
SHARED = os.environ.get("HDM_SHARED_DATA") or os.environ["HDM_DEFAULT_SHARED_DATA"]
FIGURES = ["marker_rms_m", "mean_vertical_grf_over_weight", "peak_vertical_grf_over_weight", "residual_torque_rms_nm",
           "total_positive_work_j", "total_negative_work_j", "total_positive_work_j_per_kg", "mass_kg", "frames"]


def fail(message):
    print("FAIL: " + message, file=sys.stderr)
    sys.exit(1)


def run(args, env=None, check=True, timeout=900):
    p = subprocess.run(args, capture_output=True, text=True, env=env, timeout=timeout)
    if check and p.returncode != 0:
        fail("{} exited {}:\n{}\n{}".format(" ".join(args), p.returncode, p.stdout[-3000:], p.stderr[-3000:]))
    return p


def service_dir(name):
    record = os.path.join(BUILD, "services", name + ".dir")
    if not os.path.exists(record):
        fail("the {} service is not running: {} is missing (its fixture, batch.service.{}.start, failed)".format(name, record, name))
    return open(record).read().strip()


def postgres_database(name):
    """A fresh database on the fixture's server; returns its URL."""
    url = open(os.path.join(service_dir("postgres"), "url")).read().strip()
    run(["psql", url, "-v", "ON_ERROR_STOP=1", "-q", "-c", "DROP DATABASE IF EXISTS {}".format(name), "-c",
         "CREATE DATABASE {}".format(name)])
    return url.rsplit("/", 1)[0] + "/" + name


def query(where, sql):
    return json.loads(run([HDM, "catalog", "query", where, sql, "--json"]).stdout)


def synth(path, motion, seed, noise_mm):
    run([HDM, "synth", "--motion", motion, "--noise-mm", str(noise_mm), "--seed", str(seed), "--strides", "2", "-o", path])


def corrupt_files(folder):
    """A C3D cut off inside its header's parameter section, and a TRC of garbage."""
    good = os.path.join(folder, "synth_good_for_cut.c3d")
    synth(good, "walk", 99, 1)
    with open(good, "rb") as f:
        head = f.read(700)
    os.remove(good)
    for name in os.listdir(folder):
        if name.startswith("synth_good_for_cut"):
            os.remove(os.path.join(folder, name))
    cut = os.path.join(folder, "corrupt_truncated.c3d")
    with open(cut, "wb") as f:
        f.write(head)
    junk = os.path.join(folder, "corrupt_garbage.trc")
    with open(junk, "wb") as f:
        f.write(b"PathFileType\t4\t(X/Y/Z)\tjunk.trc\n\x00\x01\x02 not a marker table \xff\xfe\n" * 3)
    return [cut, junk]


def write_manifest(path, rows):
    with open(path, "w") as f:
        f.write("path,subject,mass_kg,static,markerset,support,options\n")
        for r in rows:
            f.write(",".join([r.get("path", ""), r.get("subject", ""), str(r.get("mass_kg", "")), r.get("static", ""), "", "", ""]) + "\n")


def check_against_analyze(folder, where, rows, names):
    """The catalog's figures equal a single hdm analyze of the same trial with the same settings."""
    for r in rows:
        if os.path.basename(r["path"]) not in names:
            continue
        args = [HDM, "analyze", r["path"], "-o", os.path.join(folder, "single_" + os.path.basename(r["path"])), "--json"]
        if r.get("mass_kg"):
            args += ["--mass", str(r["mass_kg"])]
        if r.get("static"):
            args += ["--static", r["static"]]
        single = json.loads(run(args).stdout)
        got = query(where, "SELECT r.* FROM results r JOIN trials t ON t.id = r.trial_id WHERE t.path = '{}'".format(
            os.path.realpath(r["path"])))
        if len(got) != 1:
            fail("the catalog has {} result rows for {}".format(len(got), r["path"]))
        for key in FIGURES:
            a, b = single[key], got[0][key]
            if not math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12):
                fail("{}: {} is {} in the catalog but {} from hdm analyze".format(r["path"], key, b, a))
        print("  {}: catalog figures equal hdm analyze's ({})".format(os.path.basename(r["path"]), ", ".join(FIGURES)))


def check_failures(where, expected):
    failed = query(where, "SELECT path, error FROM trials WHERE status = 'failed' ORDER BY path")
    got = sorted(os.path.basename(f["path"]) for f in failed)
    if got != sorted(expected):
        fail("failed trials {} but expected {}: {}".format(got, sorted(expected), failed))
    for f in failed:
        if not f["error"] or len(f["error"]) < 10:
            fail("{} failed with no useful error: {!r}".format(f["path"], f["error"]))
        print("  failed as expected: {}: {}".format(os.path.basename(f["path"]), f["error"][:160]))


def test_postgres(folder):
    url = postgres_database("batch_pg")
    trials = os.path.join(folder, "trials")
    os.makedirs(trials)
    rows = []
    for seed in range(1, 5):
        p = os.path.join(trials, "synth_walk{}.c3d".format(seed))
        synth(p, "walk", seed, 2)
        rows.append({"path": p, "subject": "synth"})
    rows.append({"path": os.path.join(SHARED, "cmu-02_01-walk/examples/cooper-motion.c3d"), "subject": "02"})
    cut, junk = corrupt_files(trials)
    rows += [{"path": cut, "subject": "bad"}, {"path": junk, "subject": "bad"}]
    manifest = os.path.join(folder, "manifest.csv")
    write_manifest(manifest, rows)
    out = os.path.join(folder, "out")
    # Two processes at once on one catalog, as two machines would be: the row locks share the trials.
    cmd = [HDM, "batch", manifest, "-o", out, "--catalog", url, "--jobs", "2", "--no-progress", "--json"]
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    results = []
    for p in procs:
        stdout, stderr = p.communicate(timeout=900)
        if p.returncode != 0:
            fail("hdm batch exited {}:\n{}\n{}".format(p.returncode, stdout, stderr))
        results.append(json.loads(stdout))
    ran = sum(r["done"] + r["failed"] for r in results)
    print("  two processes ran {} + {} trials".format(*(r["done"] + r["failed"] for r in results)))
    if ran != len(rows):
        fail("the two processes ran {} trials between them, not {} (a trial claimed twice, or one missed)".format(ran, len(rows)))
    claims = query(out, "SELECT path, status, attempts, claimed_by FROM trials ORDER BY id")
    if len(claims) != len(rows):
        fail("the catalog holds {} trials, not {}".format(len(claims), len(rows)))
    for c in claims:
        if c["attempts"] != 1:
            fail("{} was claimed {} times".format(c["path"], c["attempts"]))
    if len(query(out, "SELECT id FROM runs")) != 2:
        fail("the runs table should hold the two processes")
    check_failures(out, ["corrupt_truncated.c3d", "corrupt_garbage.trc"])
    status = json.loads(run([HDM, "batch", "--status", "-o", out, "--json"]).stdout)
    if status["done"] != len(rows) - 2 or status["failed"] != 2:
        fail("hdm batch --status says {}".format(status))
    # Resumed: nothing done is run again; --resume keeps the failures as they are.
    again = json.loads(run(cmd + ["--resume"]).stdout)
    if again["done"] != 0 or again["failed"] != 0 or again["skipped"] != len(rows):
        fail("the rerun with --resume ran trials again: {}".format(again))
    check_against_analyze(folder, out, rows, {"synth_walk1.c3d", "cooper-motion.c3d"})
    # The folders are hdm analyze's, whole.
    for name in ["synth_walk1", "synth_walk2"]:
        run([HDM, "verify", os.path.join(out, "trials", "trials", name)])


def slurm_env():
    env = dict(os.environ)
    with open(os.path.join(service_dir("slurm"), "env")) as f:
        for line in f:
            line = line.strip()
            if line.startswith("export "):
                key, value = line[len("export "):].split("=", 1)
                env[key] = value.strip("'\"")
    return env


def wait_for_jobs(job_ids, env, timeout_s=900):
    t0 = time.time()
    while time.time() - t0 < timeout_s:
        q = run(["squeue", "-h", "-j", ",".join(job_ids), "-o", "%i %T"], env=env, check=False)
        if q.returncode == 0 and not q.stdout.strip():
            return time.time() - t0
        time.sleep(2)
    fail("the Slurm jobs {} did not finish within {} s: {}".format(job_ids, timeout_s, q.stdout))


def test_slurm(folder):
    env = slurm_env()
    url = postgres_database("batch_slurm")
    trials = os.path.join(folder, "trials")
    os.makedirs(trials)
    btk = os.path.join(SHARED, "btk-plug-in-gait/Input/C3DSamples/PiG")
    subject01 = os.path.join(SHARED, "opensim-gait2354-subject01/Pipelines/Gait2354_Simbody")
    rows = [{"path": os.path.join(SHARED, "cmu-02_01-walk/examples/cooper-motion.c3d"), "subject": "cmu02"},
            {"path": os.path.join(btk, "PiG_Motion-FlatFoot-Full.c3d"), "subject": "btk",
             "static": os.path.join(btk, "PiG_Calibration-FlatFoot-Full.c3d")},
            {"path": os.path.join(subject01, "subject01_walk1.trc"), "subject": "subject01", "mass_kg": 72.6,
             "static": os.path.join(subject01, "subject01_static.trc")}]
    for r in rows:
        if not os.path.exists(r["path"]):
            fail("the shared data file {} is missing".format(r["path"]))
    for k in range(15):
        motion = "run" if k % 5 == 4 else "walk"
        p = os.path.join(trials, "synth_{}{:02d}.c3d".format(motion, k))
        synth(p, motion, 100 + k, 1 + k % 3)
        rows.append({"path": p, "subject": "synth_" + motion, "mass_kg": 70 + k})
    rows += [{"path": p, "subject": "bad"} for p in corrupt_files(trials)]
    if len(rows) != 20:
        fail("the trial set has {} trials, not 20".format(len(rows)))
    manifest = os.path.join(folder, "manifest.csv")
    write_manifest(manifest, rows)
    out = os.path.join(folder, "out")
    sub = run([HDM, "batch", manifest, "-o", out, "--catalog", url, "--slurm", "--array", "4", "--jobs", "1", "--time", "00:30:00",
               "--submit", "--json"], env=env)
    job = json.loads(sub.stdout)["job_id"]
    print("  submitted job array {} (4 tasks)".format(job))
    waited = wait_for_jobs([job], env)
    print("  the array finished in {:.0f} s".format(waited))
    logs = sorted(os.listdir(os.path.join(out, "slurm")))
    task_logs = [l for l in logs if l.endswith(".out")]
    if len(task_logs) != 4:
        fail("expected 4 task logs in {}, found {}".format(os.path.join(out, "slurm"), logs))
    trials_in = query(url, "SELECT path, status, shard, attempts FROM trials ORDER BY id")
    if len(trials_in) != 20:
        fail("the catalog holds {} trials, not 20; task logs:\n{}".format(
            len(trials_in), "\n".join(open(os.path.join(out, "slurm", l)).read()[-1500:] for l in task_logs)))
    shards = sorted({t["shard"] for t in trials_in})
    if shards != ["0/4", "1/4", "2/4", "3/4"]:
        fail("the trials' shards are {}".format(shards))
    not_finished = [t for t in trials_in if t["status"] not in ("done", "failed")]
    if not_finished:
        fail("trials not finished: {}".format(not_finished))
    check_failures(url, ["corrupt_truncated.c3d", "corrupt_garbage.trc"])
    runs = query(url, "SELECT shard, trials_done, trials_failed FROM runs ORDER BY shard")
    if sorted(r["shard"] for r in runs) != ["0/4", "1/4", "2/4", "3/4"]:
        fail("the runs table holds {}".format(runs))
    check_against_analyze(folder, url, rows, {"cooper-motion.c3d", "synth_walk00.c3d", "subject01_walk1.trc"})
    summary = run([HDM, "catalog", "summary", out]).stdout
    print(summary)

    # Per-shard SQLite catalogs, merged by the job that runs after the array.
    small = os.path.join(folder, "small.csv")
    write_manifest(small, rows[3:6] + rows[-1:])
    out2 = os.path.join(folder, "out_sqlite")
    sub = run([HDM, "batch", small, "-o", out2, "--slurm", "--array", "2", "--jobs", "1", "--submit", "--json"], env=env)
    ids = json.loads(sub.stdout)
    waited = wait_for_jobs([ids["job_id"], ids["merge_job_id"]], env)
    print("  the SQLite array and its merge job finished in {:.0f} s".format(waited))
    merged = query(out2, "SELECT status, COUNT(*) AS n FROM trials GROUP BY status ORDER BY status")
    counts = {m["status"]: m["n"] for m in merged}
    if counts != {"done": 3, "failed": 1}:
        fail("the merged catalog holds {} (expected 3 done, 1 failed)".format(counts))
    for i in range(2):
        if not os.path.exists(os.path.join(out2, "catalog-shard-{}.sqlite".format(i))):
            fail("shard {} wrote no catalog".format(i))


def main():
    which = sys.argv[1]
    folder = tempfile.mkdtemp(prefix="hdm-batch-{}-".format(which))
    try:
        {"postgres": test_postgres, "slurm": test_slurm}[which](folder)
    finally:
        if os.environ.get("HDM_KEEP_TEST_FILES") != "1":
            shutil.rmtree(folder, ignore_errors=True)
    print("PASS: batch {}".format(which))


if __name__ == "__main__":
    main()
