"""Per-call time of `Problem.analyze()` on a preloaded problem (DRM workspace cached), to set against the
criterion median of the same Rust work (`cargo bench --bench drmsi -- drmsi_ladder_nominal`): the difference is
the binding's overhead (argument handling, the result object). Run from the repository root:

    python python/benchmarks/analyze_overhead.py
"""

import statistics
import timeit

import posture_opt as po

pb = po.Problem.load("problems/ladder.json")
pb.analyze()  # builds and caches the workspace for the nominal contact state
q = pb.nominal_q
n = 20000
for label, stmt in (("analyze()", pb.analyze), ("analyze(q)", lambda: pb.analyze(q)),
                    ("analyze().drmsi", lambda: pb.analyze().drmsi)):
    runs = timeit.repeat(stmt, number=n, repeat=7)
    per_call = [r / n * 1e6 for r in runs]
    print(f"{label:<18} median {statistics.median(per_call):7.3f} µs per call (min {min(per_call):.3f}, "
          f"{n} calls × 7)")
