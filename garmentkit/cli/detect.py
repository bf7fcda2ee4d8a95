"""``garmentkit detect IMAGE``: keypoints, person mask and clothing silhouette of one photo."""

import json
from pathlib import Path

import typer

from garmentkit.cli import OVERRIDES_HELP
from garmentkit.config import load_config
from garmentkit.errors import InputError


def _parse_box(text: str) -> tuple[float, float, float, float]:
    try:
        x0, y0, x1, y1 = (float(v) for v in text.split(","))
    except ValueError:
        raise InputError(f"--box '{text}': expected four numbers x0,y0,x1,y1 (original pixels)") from None
    if x1 <= x0 or y1 <= y0:
        raise InputError(f"--box '{text}': x1 must exceed x0 and y1 must exceed y0")
    return x0, y0, x1, y1


def detect(
    image: Path = typer.Argument(..., help="Photo of a person (JPEG, PNG, ...; any size, grey, RGBA or 16-bit)."),
    overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP),
    mask: Path = typer.Option(None, "--mask", help="Your clothing mask (same size as the photo; non-zero = garment)."),
    person: int = typer.Option(None, "--person", help="Which person in a group photo (0 = largest; see the count printed)."),
    box: str = typer.Option(None, "--box", help="Look for the person inside x0,y0,x1,y1 (original pixels)."),
    out: Path = typer.Option(None, "--out", help="Output folder [default: <output_dir>/detect]."),
) -> None:
    """Find the person and their garment (the `garment=` bundle's segmentation classes) in a photo;
    write a diagnostic PNG and a JSON of keypoints, crop transform, people count, mask areas, timings."""
    from garmentkit.atomic import write_png, write_text_atomic
    from garmentkit.components import build_frontend, load_garment
    from garmentkit.frontend.diagnostic import diagnostic_image
    from garmentkit.frontend.image_io import load_image, load_mask

    cfg = load_config(overrides or [])
    user_box = _parse_box(box) if box is not None else None
    if person is not None and user_box is not None:
        raise InputError("use either --person or --box, not both")
    spec = load_garment(cfg.garment).spec
    rgb = load_image(image)
    user_mask = load_mask(mask, rgb.shape[:2]) if mask is not None else None
    result = build_frontend(cfg).run(rgb, spec.segmentation_classes, mask=user_mask, person=person, box=user_box, reach=spec.torso_reach)

    folder = out or Path(cfg.output_dir) / "detect"
    png, report = folder / f"{image.stem}.detect.png", folder / f"{image.stem}.detect.json"
    write_png(png, diagnostic_image(rgb, result, image.name))
    summary = result.summary() | {"image": str(image), "garment": cfg.garment,
                                  "boundary": [[round(float(x), 1), round(float(y), 1)] for x, y in result.boundary]}
    write_text_atomic(report, json.dumps(summary, indent=1) + "\n")

    seen = int((result.visibility >= 0.5).sum())
    which = "given --box" if user_box else f"person {result.person_index} ({'largest' if result.person_index == 0 else 'chosen'})"
    typer.echo(f"people seen  {len(result.people)}; using {which}")
    typer.echo(f"keypoints    {seen} of {len(result.visibility)} visible; crop {result.crop.box} -> {result.crop.size} px")
    typer.echo(f"clothing     {summary['mask_areas']['clothing_px']} px ({', '.join(spec.segmentation_classes)}; {result.clothing_source}), "
               f"person {summary['mask_areas']['person_px']} px")
    typer.echo(f"time         {result.timings_ms['total']:.0f} ms")
    typer.echo(f"wrote        {png}\n             {report}")


def register(app: typer.Typer) -> None:
    app.command("detect")(detect)
