"""Write DEMO_OUT/index.md linking every part's index page, picture and table.

Usage: python tools/demo_index.py DEMO_OUT
"""
import os
import sys

PICTURES = (".png", ".jpg")
TABLES = (".md", ".csv", ".json", ".jsonl")


def main(out_dir):
    lines = ["# rank1-lattice demo", "", "Each part's own page comes first, then every picture and table it wrote.", ""]
    for part in sorted(os.listdir(out_dir)):
        folder = os.path.join(out_dir, part)
        if not os.path.isdir(folder):
            continue
        lines.append(f"## {part}")
        lines.append("")
        if os.path.exists(os.path.join(folder, "index.md")):
            lines.append(f"- [{part}/index.md]({part}/index.md)")
        for root, _, files in sorted(os.walk(folder)):
            for name in sorted(files):
                path = os.path.relpath(os.path.join(root, name), out_dir)
                if name == "index.md" and root == folder:
                    continue
                if name.endswith(PICTURES):
                    lines.append(f"- ![{path}]({path})")
                elif name.endswith(TABLES):
                    lines.append(f"- [{path}]({path})")
        lines.append("")
    with open(os.path.join(out_dir, "index.md"), "w") as stream:
        stream.write("\n".join(lines))


if __name__ == "__main__":
    main(sys.argv[1])
