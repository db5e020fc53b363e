"""A sweep on Ray: DQN-HER and GDH-DQN on the paper's 10x10 map, three seeds each (``--seeds``),
tabulated as `marsnav reproduce --table 3` tabulates its runs. A second run into the same OUT trains
nothing that ended and continues what stopped.

    python python/examples/sweep.py [OUT] [--address auto] [--seeds 3] [--episodes 3000]
"""

import argparse

import marsnav.ray


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", nargs="?", default="runs/sweep-10x10")
    parser.add_argument("--address", default=None, help="a Ray cluster: auto, or ray://HOST:10001")
    parser.add_argument("--episodes", type=int, default=3000)
    parser.add_argument("--seeds", type=int, default=3, help="seeds per algorithm (0, 1, ...)")
    args = parser.parse_args()
    grid = {"algo": ["dqn-her", "gdh-dqn"], "terrain": ["paper-10x10"], "episodes": [args.episodes]}
    table = marsnav.ray.sweep(grid, seeds=range(args.seeds), out=args.out, address=args.address)
    for row in table["rows"]:
        ours = row["ours"]
        print(f"{row['algo']:>8} on {row['map']}: highest training success {100 * ours['train']['highest_success_rate']:.1f} %,"
              f" greedy success {100 * ours['eval']['success_rate']:.1f} % (mean of {len(ours['seeds'])} seeds)")
    print(f"table in {args.out}/table-3.md")


if __name__ == "__main__":
    main()
