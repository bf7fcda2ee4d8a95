"""Command-line options shared by the scripts that measure the front end on rendered samples
(``scripts/measure_bridge.py``, ``scripts/measure_upper_body.py``); argparse only, so ``--help``
answers before the scripts import anything heavy."""

import argparse


def bridge_parser(doc: str, photos: int, seed: int) -> argparse.ArgumentParser:
    """A parser with ``--photos``, ``--seed``, ``--garment`` and ``--yaw``; ``doc``'s first paragraph describes it."""
    parser = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    parser.add_argument("--photos", type=int, default=photos, help="per framing")
    parser.add_argument("--seed", type=int, default=seed)
    parser.add_argument("--garment", default="tshirt")
    parser.add_argument("--yaw", type=float, default=45.0, help="camera yaw range +-degrees (180: all round)")
    return parser
