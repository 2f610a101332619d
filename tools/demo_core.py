"""Demo, core part: every search on a table of n, weighted domains, the
paper's Table 1 sequences and Figure 9's anisotropic lattices (n = 56).

Usage: python tools/demo_core.py OUT_DIR
"""
import os
import sys

import rank1_lattice as r1

TABLE_N = (56, 127, 134, 210, 512, 1024, 4096, 16384, 65536, 10**6, 2**31 - 1, 2**40)
SLOW_LIMIT = 10**6          # korobov and exhaustive are O(n log n)
RING_LIMIT = 2**32
ASPECTS = ((4, 1), (16, 9), (1, 3))
FIGURE9_WIDTHS = [round(0.1 * i, 1) for i in range(1, 11)]


def search_rows():
    rows = ["| n | method | g | λ1² (exact) | bound ratio | optimal | ms |", "|---|---|---|---|---|---|---|"]
    for n in TABLE_N:
        best = r1.search(n, "exact")
        for method in ("exact", "ring", "korobov", "exhaustive"):
            if method in ("korobov", "exhaustive") and n > SLOW_LIMIT or method == "ring" and n > RING_LIMIT:
                continue
            res = best if method == "exact" else r1.search(n, method)
            rows.append(f"| {n} | {method} | {res.g} | {res.min_dist_sq} | {res.bound_ratio:.6f} | "
                        f"{'yes' if res.min_dist_sq == best.min_dist_sq else 'no'} | {res.seconds * 1e3:.3f} |")
    return rows


def aspect_rows():
    rows = ["| n | aspect X:Y | exact g | ring g | weighted λ1² exact / ring | bound ratio |", "|---|---|---|---|---|---|"]
    for n in (512, 4096, 65536):
        for aspect in ASPECTS:
            e, r = r1.search(n, aspect=aspect), r1.search(n, "ring", aspect=aspect)
            rows.append(f"| {n} | {aspect[0]}:{aspect[1]} | {e.g} | {r.g} | {e.min_dist_sq} / {r.min_dist_sq} | "
                        f"{e.bound_ratio:.6f} |")
    return rows


def sequence_rows():
    first = r1.sequence_search(3, 7, m_min=2, method="initial", initial=(1, 3))
    second = r1.sequence_search(3, 7, m_min=1, method="restricted")
    rows = ["| m | d(m) first approach | d(m) second approach |", "|---|---|---|"]
    second_d = dict(zip(range(second.m_min, second.m_max + 1), second.d))
    for m, d in zip(range(first.m_min, first.m_max + 1), first.d):
        rows.append(f"| {m} | {d} | {second_d[m]} |")
    rows.append(f"| Σ | {sum(first.d)} | {sum(second_d[m] for m in range(2, 8))} |")
    rows.append("")
    rows.append(f"Generators: first approach {first.g} ({first.seconds * 1e3:.1f} ms), "
                f"second approach {second.g} ({second.seconds * 1e3:.1f} ms). Paper: (82,129) and (47,19).")
    return rows


def figure9(out_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 5, figsize=(15, 6.4))
    rows = ["| w | g | λ1² | w_L | ω | similarity |", "|---|---|---|---|---|---|"]
    for ax, width in zip(axes.flat, FIGURE9_WIDTHS):
        res = r1.anisotropic_search(56, width, angle=303)
        pts = r1.points(56, res.g)
        ax.scatter(pts[:, 0], pts[:, 1], s=9, color="black")
        ax.set_title(f"w={width}: g={res.g}, w_L={res.w_L:.2f}", fontsize=9)
        ax.set_aspect("equal")
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        ax.set_xticks([])
        ax.set_yticks([])
        rows.append(f"| {width} | {res.g} | {res.min_dist_sq} | {res.w_L:.3f} | {res.omega} | {res.similarity:.4f} |")
    fig.suptitle("Anisotropic rank-1 lattices, n = 56, d = (cos 303°, sin 303°) (paper Figure 9)")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "figure9_anisotropic.png"), dpi=90)
    plt.close(fig)
    return rows


def main(out_dir):
    os.makedirs(out_dir, exist_ok=True)
    lines = ["# Core: exact searches", "",
             "Every search on a table of n (exact λ1² of the n-scaled lattice; bound ratio = d_min over the",
             "hexagonal bound; optimal = equals the exact search, which equals exhaustive search).", ""]
    lines += search_rows()
    lines += ["", "## Weighted norms (rectangular domains, Section 4)", ""] + aspect_rows()
    lines += ["", "## Lattice sequences, base 3 (Table 1)", ""] + sequence_rows()
    lines += ["", "## Anisotropic lattices (Figure 9)", "", "![Figure 9](figure9_anisotropic.png)", ""]
    lines += figure9(out_dir)
    with open(os.path.join(out_dir, "index.md"), "w") as stream:
        stream.write("\n".join(lines) + "\n")
    print(f"wrote {out_dir}/index.md")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "demo_output/core")
