"""Real-time factor of the writer: seconds of writing per second of computation, for the letter
"m" and for a sentence, DP and the pseudo-inverse baseline measured side by side in one run
(best of ``REPEAT``; planning = letters + smoothing + basic IK + eq. 26-28, run = the closed loop).
Goal: >= 100x. Usage: python bench/bench_writing.py"""

import time

import biomech
from biomech.writing import writer
from biomech.writing.simulate import DT

REPEAT = 3
TEXTS = ("m", "the quick brown fox")


def best(f):
    times = []
    for _ in range(REPEAT):
        t0 = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main() -> None:
    model = biomech.load("writer5")
    print(f"step h = {DT * 1e3:.1f} ms; real-time factor = writing time / computation time")
    print(f"{'text':>22} {'T [s]':>7} {'steps':>6} {'plan [ms]':>10} {'dp [ms]':>9} {'pinv [ms]':>10} {'RTF dp':>8} {'RTF pinv':>9}")
    for text in TEXTS:
        t_plan, plan = best(lambda: writer.make_plan(model, text))
        t_dp, _ = best(lambda: writer.run(plan, "dp"))
        t_pinv, _ = best(lambda: writer.run(plan, "pinv"))
        T = plan.t[-1]
        print(f"{text!r:>22} {T:7.2f} {len(plan.t):6d} {t_plan * 1e3:10.1f} {t_dp * 1e3:9.1f} {t_pinv * 1e3:10.1f}"
              f" {T / (t_plan + t_dp):7.1f}x {T / (t_plan + t_pinv):8.1f}x")


if __name__ == "__main__":
    main()
