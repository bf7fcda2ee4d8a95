"""The texture image an OBJ's material names: ``mtllib`` files beside the OBJ, ``map_Kd`` in them."""

import re
from pathlib import Path

from garmentkit.garment.uv import read_texture

_MTLLIB = re.compile(r"^mtllib[ \t]+([^\r\n]+?)[ \t]*$", re.MULTILINE)
_MAP_KD = re.compile(r"^[ \t]*map_Kd[ \t]+([^\r\n]+?)[ \t]*$", re.MULTILINE | re.IGNORECASE)


def _files(folder: Path, value: str) -> list[Path]:
    """Files a statement's value may name: all of it (a name with spaces) or each word (``mtllib
    a.mtl b.mtl``; ``map_Kd -s 1 1 1 cloth.png``)."""
    names = [value, *value.split()]
    return [folder / name.replace("\\", "/") for name in dict.fromkeys(names)]


def _readable(image: Path) -> bool:
    try:
        read_texture(image)
    except ValueError:
        return False
    return True


def material_texture(obj: Path) -> Path | None:
    """The first ``map_Kd`` image of the OBJ's material libraries that exists and OpenCV reads
    (names relative to the file naming them), or None."""
    obj = Path(obj)
    text = obj.read_bytes().decode("utf-8", "replace")
    for mtl in (f for value in _MTLLIB.findall(text) for f in _files(obj.parent, value)):
        if mtl.is_file():
            for value in _MAP_KD.findall(mtl.read_text(errors="replace")):
                found = [image for image in _files(mtl.parent, value) if image.is_file() and _readable(image)]
                if found:
                    return found[0]
    return None
