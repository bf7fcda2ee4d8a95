"""``BodyModel`` over anny (Apache-2.0, ships its data; no SMPL, no download).

anny is built with ``topology="anny-full"`` so MakeHuman's helper geometry (the ``helper-tights``
bodysuit and ``helper-skirt`` tube) is shaped and posed with the body; the built-in garments are cut
from it. The body surface is the ``body`` group (the first ``BODY_VERTEX_COUNT`` vertices).
The model data is cached under ``garmentkit.paths.cache_dir() / "anny"`` (or ``ANNY_CACHE_DIR``;
first build about a minute and about 900 MB, later builds a few seconds); ``watch_cache_build``
reports that first build's progress (``garmentkit warmup`` shows it).
"""

import functools
import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import roma
import torch
import trimesh

from garmentkit.body.anny_rig import anny_rig, part_of_bone
from garmentkit.body.anny_shapes import AnnyShapePrior
from garmentkit.body.model import BodyModel, BodyState, Rig
from garmentkit.geometry import nondegenerate
from garmentkit.paths import cache_dir

BODY_VERTEX_COUNT = 13380
#: Canonical body: a young adult of average build, halfway between the female and male ends.
CANONICAL_PHENOTYPE = {"gender": 0.5, "age": 0.8, "muscle": 0.5, "weight": 0.5, "height": 0.5, "proportions": 0.5}


#: Blend-shape target files (``.target.gz``) anny reads when it builds its model data for the first
#: time, by anny version (counted for the pinned one); for another version the count has no total.
BUILD_TARGET_FILES = {"0.6.2": 1136}


def anny_cache_dir() -> Path:
    """Where anny caches its built model data: ``ANNY_CACHE_DIR``, else ``cache_dir() / "anny"``."""
    return Path(os.environ.get("ANNY_CACHE_DIR", str(cache_dir() / "anny")))


def _import_anny():
    os.environ.setdefault("ANNY_CACHE_DIR", str(cache_dir() / "anny"))
    import anny
    import anny.paths

    anny.paths.set_anny_cache_path(os.environ["ANNY_CACHE_DIR"])
    return anny


@contextmanager
def watch_cache_build(on_build: Callable[[int | None], None], on_target: Callable[[], None]) -> Iterator[None]:
    """Report anny's first-time cache build while an ``AnnyBodyModel`` is made inside the block:
    ``on_build(total)`` once, when the build starts reading the blend-shape targets (``total``: how
    many it reads, ``BUILD_TARGET_FILES``, or None for an unknown anny version), then ``on_target()``
    after each target file read (most of the build's time, though the first few hundred files are
    the large ones). With the cache present nothing is reported.

    It wraps anny's one function that reads a target file (``anny.models.full_model.load_blend_shape``)
    for the block's duration; the build itself is unchanged."""
    anny = _import_anny()
    import anny.models.full_model as full_model

    read = full_model.load_blend_shape
    started = False

    def counted(*args, **kwargs):
        nonlocal started
        if not started:
            started = True
            on_build(BUILD_TARGET_FILES.get(anny.__version__))
        shape = read(*args, **kwargs)
        on_target()
        return shape

    full_model.load_blend_shape = counted
    try:
        yield
    finally:
        full_model.load_blend_shape = read


class AnnyBodyModel(BodyModel):
    """The anny body in garmentkit's canonical frame, float32 on the CPU."""

    name = "anny"

    def __init__(self) -> None:
        anny = _import_anny()
        import anny.utils.obj_utils as obj_utils
        from anny.paths import get_anny_root_dir

        model = anny.Anny(topology="anny-full", skinning_method="lbs").to(dtype=torch.float32)
        model.eval()
        self._model = model
        self._kept_points: tuple[torch.Tensor, ...] | None = None  # ``_points_bases``' last set
        self.bone_labels = list(model.bone_labels)
        self.shape_names = list(model.phenotype_labels)
        regressor = anny.KeypointsRegressor.coco(model)
        self.keypoint_names = list(regressor.labels)
        weights = regressor.regression_weights.detach().numpy().astype(np.float32)
        weights = weights[:, :BODY_VERTEX_COUNT]
        self._regressor = weights / weights.sum(axis=1, keepdims=True)
        _, _, groups = obj_utils.load_obj_file(str(get_anny_root_dir() / "data/mpfb2/3dobjs/base.obj"), dtype=torch.float32)
        self._group_quads = {name: g["face_vertex_indices"].numpy().astype(np.int64) for name, g in groups.items()}
        self._canonical_shape = np.array([CANONICAL_PHENOTYPE[n] for n in self.shape_names], dtype=np.float32)
        full_weights = model.dense_vertex_bone_weights.detach().numpy().astype(np.float32)
        self._skinning = full_weights[:BODY_VERTEX_COUNT]
        self._full_skinning = full_weights
        # anny's identity pose puts the root bone at the origin; that posed body is the canonical one,
        # so bone transforms are reported relative to it (identity for canonical pose and shape).
        self._canonical_inverse = torch.eye(4)
        with torch.no_grad():
            vertices, transforms = self._full_forward(None, None)
        self._canonical_inverse = torch.linalg.inv(transforms[0])
        self._full_rest = vertices[0].numpy().astype(np.float32)
        heads = np.asarray(model.get_rest_model(model.get_phenotype_blendshape_coefficients(**CANONICAL_PHENOTYPE))["rest_bone_heads"][0])
        self._rest_joints = (heads + transforms[0, :, :3, 3].numpy()).astype(np.float32)
        self._rest_keypoints = self._regressor @ self._full_rest[:BODY_VERTEX_COUNT]
        # degenerate quads (a repeated corner) give degenerate triangles, dropped
        self._faces = nondegenerate(self._full_rest, trimesh.geometry.triangulate_quads(self._group_quads["body"]))
        self._rig = anny_rig(self.bone_labels)
        self._bone_parts = [part_of_bone(b) for b in self.bone_labels]
        self._shape_prior = AnnyShapePrior(self.shape_names)

    @property
    def faces(self) -> np.ndarray:
        return self._faces

    @property
    def rest_vertices(self) -> np.ndarray:
        return self._full_rest[:BODY_VERTEX_COUNT]

    @property
    def rest_joints(self) -> np.ndarray:
        return self._rest_joints

    @property
    def rest_keypoints(self) -> np.ndarray:
        return self._rest_keypoints

    @property
    def skinning_weights(self) -> np.ndarray:
        return self._skinning

    @property
    def keypoint_regressor(self) -> np.ndarray:
        return self._regressor

    @property
    def canonical_shape(self) -> np.ndarray:
        return self._canonical_shape

    @property
    def bone_parts(self) -> list[str]:
        return self._bone_parts

    @property
    def rig(self) -> Rig:
        return self._rig

    def sample_shape(self, rng: np.random.Generator, cfg) -> np.ndarray:
        return self._shape_prior.sample(rng, cfg)

    def _full_forward(self, pose: torch.Tensor | None, shape: torch.Tensor | None) -> tuple[torch.Tensor, torch.Tensor]:
        """anny's forward pass, keeping the rest-to-posed bone transforms it skins with."""
        model = self._model
        if shape is None:
            shape = torch.from_numpy(self._canonical_shape)[None]
        if pose is None:
            pose = self.identity_pose(shape.shape[0])
        pose, phenotype, local, facial = model.get_tensor_inputs(pose, shape, None, None)
        coefficients = model._get_phenotype_blendshape_coefficients(phenotype, local, facial)
        rest = model.get_rest_model(coefficients)
        transforms, _ = model.get_bone_transforms(pose, rest["rest_bone_poses"])
        rest_vertices = rest["rest_vertices"].expand(transforms.shape[0], -1, -1)
        return model.get_skinned_vertices(rest_vertices, transforms), transforms @ self._canonical_inverse

    def keypoints_and_points(self, pose: torch.Tensor, shape: torch.Tensor, points: torch.Tensor
                             ) -> tuple[torch.Tensor, torch.Tensor]:
        """``BodyModel.keypoints_and_points`` without skinning the whole surface: the keypoints are
        linear in the bone transforms once the regressor, the skinning weights and the blend shapes
        are contracted (``_keypoint_bases``), and only the ``points`` are shaped and skinned. Equal to
        ``forward`` (tests/test_body_model.py) for anny's cached bone orientations; other settings of
        anny take the default."""
        model = self._model
        if model.bone_orientation != "cached" or model.rest_orientation_refiner is not None or model.root_identity_orientation:
            return super().keypoints_and_points(pose, shape, points)
        pose, phenotype, local, facial = model.get_tensor_inputs(pose, shape, None, None)
        coefficients = model._get_phenotype_blendshape_coefficients(phenotype, local, facial)
        heads = model.template_bone_heads[None] + torch.einsum("cjd,bc->bjd", model.bone_heads_blendshapes, coefficients)
        orientation = roma.special_procrustes(model.bone_template_orientation_matrices[None]
                                              + torch.einsum("ba,akij->bkij", coefficients, model.bone_orientation_blendshapes))
        rest_poses = roma.Rigid(linear=orientation, translation=heads).to_homogeneous()
        transforms, _ = model.get_bone_transforms(pose, rest_poses)
        base, blend, reach = self._keypoint_bases
        rest = base[None] + torch.einsum("bc,ckjd->bkjd", coefficients, blend)  # (B, K, J, 3) regressed rest points per bone
        keypoints = torch.einsum("bjmn,bkjn->bkm", transforms[..., :3, :3], rest) + torch.einsum("kj,bjm->bkm", reach, transforms[..., :3, 3])
        template, shapes, weights = self._points_bases(points)
        surface = template[None] + torch.einsum("cpd,bc->bpd", shapes, coefficients)
        skin = torch.einsum("nj,bjik->bnik", weights, transforms[..., :3, :])
        return keypoints, (skin[..., :3] * surface[..., None, :]).sum(-1) + skin[..., 3]

    def _points_bases(self, points: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Template (N, 3), blend shapes (C, N, 3) and skinning weights (N, J) of the vertices
        ``points``, kept for the last set asked (a fit asks for the same one every step)."""
        kept = self._kept_points
        if kept is None or not torch.equal(kept[0], points):
            model = self._model
            kept = (points.clone(), model.template_vertices[points], model.blendshapes[:, points].contiguous(),
                    model.dense_vertex_bone_weights[points])
            self._kept_points = kept
        return kept[1:]

    @functools.cached_property
    def _keypoint_bases(self) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """The keypoint regressor contracted with the skinning weights and the rest surface:
        ``base`` (K, J, 3) = sum_v r_kv w_vj template_v, ``blend`` (C, K, J, 3) the same of each blend
        shape, ``reach`` (K, J) = sum_v r_kv w_vj; each keypoint's own vertices only (0.1 s, once)."""
        model = self._model
        with torch.no_grad():
            regressor = torch.from_numpy(self._regressor)
            weights = model.dense_vertex_bone_weights[:BODY_VERTEX_COUNT]
            template, shapes = model.template_vertices[:BODY_VERTEX_COUNT], model.blendshapes[:, :BODY_VERTEX_COUNT]
            base, blend = [], []
            for row in regressor:
                used = torch.nonzero(row).flatten()
                weighted = row[used, None] * weights[used]  # (n, J)
                base.append(weighted.T @ template[used])
                blend.append(torch.einsum("nj,cnd->cjd", weighted, shapes[:, used]))
            return torch.stack(base), torch.stack(blend, dim=1), regressor @ weights

    def forward(self, pose: torch.Tensor | None = None, shape: torch.Tensor | None = None) -> BodyState:
        vertices, transforms = self._full_forward(pose, shape)
        body = vertices[:, :BODY_VERTEX_COUNT]
        keypoints = torch.einsum("kv,bvd->bkd", torch.from_numpy(self._regressor), body)
        return BodyState(vertices=body, keypoints=keypoints, bone_transforms=transforms)

    # anny-specific: MakeHuman helper geometry, used to make the built-in garments.
    def helper_mesh(self, group: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Canonical helper geometry ``group`` (e.g. ``helper-tights``): (vertices, quads, skinning).

        Quads index the returned vertices; skinning is (N, J) like ``skinning_weights``.
        """
        if group not in self._group_quads:
            raise KeyError(f"anny has no mesh group '{group}'")
        quads = self._group_quads[group]
        used, inverse = np.unique(quads, return_inverse=True)
        return self._full_rest[used], inverse.reshape(quads.shape), self._full_skinning[used]
