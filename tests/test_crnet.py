"""CRNet, its deformation basis and its config: shapes, layouts, a tiny overfit, checkpoints."""

import math

import numpy as np
import pytest
import torch
from safetensors.torch import load_file, save_file

from garmentkit import body2d
from garmentkit.errors import ConfigError
from garmentkit.model import basis as linear_basis
from garmentkit.model.basis import DeformationBasis, fit_deformation_basis
from garmentkit.model.config import PRESETS, LossConfig, ModelConfig, preset
from garmentkit.model.crnet import CRNet, camera_statistics, yaw_from_sincos
from garmentkit.model.losses import supervised_loss

#: A small net for fast checks (32 px, three blocks).
TINY = dict(resolution=32, widths=[8, 16, 32], pool_size=2, compressor_channels=8, compressor_dim=32,
            basis_size=8, head_hidden=[64], camera_hidden=[32])


def random_basis(vertex_count: int, k: int, seed: int = 0) -> DeformationBasis:
    """Orthogonal rows moving each coordinate by about 2 cm per unit coefficient, a random mean."""
    rng = np.random.default_rng(seed)
    rows = np.linalg.qr(rng.normal(size=(vertex_count * 3, k)))[0].T * 0.02 * np.sqrt(vertex_count * 3)
    mean = rng.normal(scale=0.01, size=vertex_count * 3)
    return DeformationBasis(mean.astype(np.float32), rows.astype(np.float32), np.full(k, 1.0 / k, np.float32))


def randomise_last_layers(net: CRNet, seed: int = 0) -> None:
    """The output layers start at zero; give them weights so outputs depend on the input."""
    generator = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for head in (net.deformation_head, net.camera_head):
            last = head.mlp[-1]
            last.weight.copy_(torch.randn(last.weight.shape, generator=generator) * 0.3)
            last.bias.copy_(torch.randn(last.bias.shape, generator=generator) * 0.3)


@pytest.mark.parametrize("vertex_count", [1000, 5038])
def test_output_shapes(vertex_count):
    cfg = ModelConfig()
    net = CRNet(cfg, vertex_count, random_basis(vertex_count, cfg.basis_size))
    out = net(torch.rand(3, body2d.CHANNELS, cfg.resolution, cfg.resolution))
    assert out.delta.shape == (3, vertex_count, 3)
    assert out.camera.shape == (3, 6)
    assert out.yaw_sincos.shape == (3, 2)
    assert out.coefficients.shape == (3, cfg.basis_size)


def test_basis_head_is_mean_plus_coefficients_times_basis():
    cfg = ModelConfig(**TINY)
    fitted = random_basis(500, cfg.basis_size)
    net = CRNet(cfg, 500, fitted).eval()
    randomise_last_layers(net)
    with torch.no_grad():
        out = net(torch.rand(4, body2d.CHANNELS, 32, 32))
    expected = torch.from_numpy(fitted.mean) + out.coefficients @ torch.from_numpy(fitted.basis)
    assert out.coefficients.abs().max() > 0.1
    torch.testing.assert_close(out.delta, expected.reshape(4, 500, 3))
    torch.testing.assert_close(net.deformation_head.coefficients_of(out.delta), out.coefficients, atol=1e-4, rtol=1e-4)


def test_fresh_net_predicts_the_mean_deformation_and_camera():
    cfg = ModelConfig(**TINY)
    fitted = random_basis(200, cfg.basis_size)
    net = CRNet(cfg, 200, fitted)
    mean, std = np.array([0.1, -0.05, 0.02, -0.03, 0.2], np.float32), np.array([0.2, 0.1, 0.05, 0.05, 0.1], np.float32)
    net.camera_head.set_normalisation(mean, std)
    out = net(torch.rand(2, body2d.CHANNELS, 32, 32))
    torch.testing.assert_close(out.delta, torch.from_numpy(fitted.mean).reshape(1, 200, 3).expand(2, -1, -1))
    expected = torch.tensor([0.0, *mean[:4], math.exp(mean[4])]).expand(2, -1)
    torch.testing.assert_close(out.camera, expected)


def test_camera_layout_and_yaw_range():
    cfg = ModelConfig(**TINY)
    net = CRNet(cfg, 100).eval()
    randomise_last_layers(net)
    mean, std = np.array([0.0, 0.0, 0.1, -0.1, 0.0], np.float32), np.array([0.1, 0.1, 0.05, 0.05, 0.1], np.float32)
    net.camera_head.set_normalisation(mean, std)
    with torch.no_grad():
        features = net.features(torch.rand(64, body2d.CHANNELS, 32, 32))
        raw = net.camera_head.mlp(features)
        camera, sincos = net.camera_head(features)
    torch.testing.assert_close(sincos.norm(dim=1), torch.ones(64))
    torch.testing.assert_close(camera[:, 0], torch.atan2(sincos[:, 0], sincos[:, 1]))
    torch.testing.assert_close(camera[:, 1:5], raw[:, 2:6] * torch.from_numpy(std[:4]) + torch.from_numpy(mean[:4]))
    torch.testing.assert_close(camera[:, 5], torch.exp(raw[:, 6] * std[4] + mean[4]))
    yaw = yaw_from_sincos(torch.tensor([[-0.0, -1.0], [0.0, -1.0], [-1e-7, -1.0], [1.0, 0.0], [-1.0, 0.0]]))
    assert (yaw > -math.pi).all() and (yaw <= math.pi + 1e-6).all()
    assert yaw[0] == pytest.approx(math.pi) and yaw[4] == pytest.approx(-math.pi / 2)


def test_camera_statistics_normalise_the_regressed_quantities():
    rng = np.random.default_rng(1)
    cameras = np.column_stack([rng.uniform(-3, 3, 500), rng.normal(0.1, 0.2, 500), rng.normal(0, 0.05, 500),
                               rng.normal(0.02, 0.04, 500), rng.normal(-0.01, 0.04, 500), np.exp(rng.normal(0.1, 0.05, 500))])
    mean, std = camera_statistics(cameras)
    np.testing.assert_allclose(mean, [0.1, 0.0, 0.02, -0.01, 0.1], atol=0.02)
    np.testing.assert_allclose(std, [0.2, 0.05, 0.04, 0.04, 0.05], rtol=0.15)


def test_tiny_overfit_reduces_supervised_loss():
    torch.manual_seed(0)
    cfg = ModelConfig(**TINY)
    vertices = 300
    fitted = random_basis(vertices, cfg.basis_size, seed=2)
    generator = torch.Generator().manual_seed(3)
    s = torch.rand(64, body2d.CHANNELS, 32, 32, generator=generator)
    coefficients = torch.randn(64, cfg.basis_size, generator=generator)
    delta = linear_basis.reconstruct(coefficients, torch.from_numpy(fitted.mean), torch.from_numpy(fitted.basis))
    camera = torch.cat([torch.rand(64, 1, generator=generator) * 2 * math.pi - math.pi,
                        torch.randn(64, 4, generator=generator) * 0.05,
                        torch.exp(torch.randn(64, 1, generator=generator) * 0.05)], dim=1)
    net = CRNet(cfg, vertices, fitted)
    optimizer = torch.optim.Adam(net.parameters(), lr=3e-3)
    loss_cfg = LossConfig()
    losses = []
    for _ in range(150):
        out = net(s)
        loss = supervised_loss(out, delta, camera, loss_cfg, net.deformation_head.coefficients_of(delta))["total"]
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        losses.append(loss.item())
    # about 50,000x with these seeds; at least 400x over six other seeds
    assert losses[-1] < losses[0] / 50, (losses[0], losses[-1])


def test_state_dict_round_trip_through_safetensors(tmp_path):
    cfg = ModelConfig(**TINY)
    net = CRNet(cfg, 400, random_basis(400, cfg.basis_size))
    randomise_last_layers(net)
    net.camera_head.set_normalisation(np.full(5, 0.1, np.float32), np.full(5, 0.5, np.float32))
    net.train()
    net(torch.rand(8, body2d.CHANNELS, 32, 32))  # moves the BatchNorm running statistics
    net.eval()
    save_file(net.state_dict(), str(tmp_path / "model.safetensors"))
    loaded = CRNet(cfg, 400)  # no basis: the buffers come from the checkpoint
    loaded.load_state_dict(load_file(str(tmp_path / "model.safetensors")))
    loaded.eval()
    s = torch.rand(2, body2d.CHANNELS, 32, 32)
    with torch.no_grad():
        a, b = net(s), loaded(s)
    assert torch.equal(a.delta, b.delta) and torch.equal(a.camera, b.camera)


def test_default_checkpoint_fits_in_10_mb(tmp_path):
    cfg = preset("default")
    net = CRNet(cfg, 5038, random_basis(5038, cfg.basis_size))
    save_file(net.state_dict(), str(tmp_path / "model.safetensors"))
    assert (tmp_path / "model.safetensors").stat().st_size <= 10e6


def test_flatten_compressors_and_dense_head():
    cfg = ModelConfig(**{**TINY, "compressor": "flatten", "head": "dense"})
    fitted = random_basis(250, cfg.basis_size)
    net = CRNet(cfg, 250, fitted)
    assert [c.fc.in_features for c in net.encoder.compressors] == [8 * 16 * 16, 8 * 8 * 8, 8 * 4 * 4]
    out = net(torch.rand(2, body2d.CHANNELS, 32, 32))
    assert out.delta.shape == (2, 250, 3) and out.coefficients is None
    torch.testing.assert_close(out.delta[0], torch.from_numpy(fitted.mean).reshape(250, 3))  # the mean as offset
    with pytest.raises(ValueError, match="no basis"):
        net.deformation_head.coefficients_of(out.delta)


def test_presets_are_complete_and_valid():
    for name, fields in PRESETS.items():
        assert set(fields) == set(ModelConfig.__dataclass_fields__), name
        ModelConfig(**fields)
    paper = preset("paper")
    assert paper.resolution == 256 and len(paper.widths) * paper.compressor_dim == 2048 and paper.head == "dense"
    with pytest.raises(ConfigError, match="model"):
        preset("huge")


@pytest.mark.parametrize("override, key", [
    (dict(resolution=100), "model.resolution"),
    (dict(compressor="max"), "model.compressor"),
    (dict(head="mlp"), "model.head"),
    (dict(widths=[]), "model.widths"),
    (dict(pool_size=8), "model.pool_size"),
    (dict(head_hidden=[0]), "model.head_hidden"),
])
def test_model_config_range_checks(override, key):
    with pytest.raises(ConfigError, match=key):
        ModelConfig(**override)


def test_loss_config_range_checks():
    with pytest.raises(ConfigError, match="loss.silhouette_threshold"):
        LossConfig(silhouette_threshold=0.0)
    with pytest.raises(ConfigError, match="loss.delta_scale_m"):
        LossConfig(delta_scale_m=-1.0)


def test_wrong_input_size_is_refused():
    net = CRNet(ModelConfig(**TINY), 10)
    with pytest.raises(ValueError, match="expects inputs"):
        net(torch.rand(1, body2d.CHANNELS, 64, 64))


def low_rank_deltas(count: int, vertices: int, rank: int, noise: float, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Deltas (count, vertices, 3) spanned by ``rank`` random directions (returned, (rank, 3V))."""
    rng = np.random.default_rng(seed)
    directions = np.linalg.qr(rng.normal(size=(vertices * 3, rank)))[0].T
    scales = np.geomspace(0.1, 0.01, rank)
    data = 0.02 + (rng.normal(size=(count, rank)) * scales) @ directions + rng.normal(scale=noise, size=(count, vertices * 3))
    return data.reshape(count, vertices, 3), directions


def test_basis_recovers_a_low_rank_span():
    deltas, directions = low_rank_deltas(300, 200, rank=6, noise=1e-5)
    fitted = fit_deformation_basis(deltas, 6)
    assert fitted.mean.shape == (600,) and fitted.basis.shape == (6, 600)
    assert fitted.explained_variance_ratio.sum() > 0.999
    unit = fitted.basis / np.linalg.norm(fitted.basis, axis=1, keepdims=True)
    # every true direction lies in the fitted span
    np.testing.assert_allclose(np.linalg.norm(directions @ unit.T, axis=1), 1.0, atol=1e-4)
    # coefficients of the training data have unit variance
    tensors = [torch.from_numpy(a) for a in (fitted.mean, fitted.basis)]
    coefficients = linear_basis.coefficients(torch.from_numpy(deltas).float(), *tensors)
    np.testing.assert_allclose(coefficients.std(dim=0).numpy(), 1.0, rtol=1e-3)
    error = linear_basis.reconstruct(coefficients, *tensors) - torch.from_numpy(deltas).float()
    assert error.abs().max() < 1e-4


def test_basis_is_deterministic_and_reports_held_variance():
    deltas, _ = low_rank_deltas(400, 100, rank=10, noise=1e-3)
    a = fit_deformation_basis(deltas, 4, max_samples=200, seed=5)
    b = fit_deformation_basis(deltas, 4, max_samples=200, seed=5)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    full = fit_deformation_basis(deltas, 4)
    flat = deltas.reshape(400, -1) - deltas.reshape(400, -1).mean(axis=0)
    unit = full.basis / np.linalg.norm(full.basis, axis=1, keepdims=True)
    held = (flat @ unit.T).var(axis=0) / flat.var(axis=0).sum()
    np.testing.assert_allclose(full.explained_variance_ratio, held, rtol=1e-3)
    assert np.all(np.diff(full.explained_variance_ratio) <= 0) and full.explained_variance_ratio.sum() < 1.0


def test_basis_of_rank_deficient_data_stays_finite():
    deltas, _ = low_rank_deltas(50, 30, rank=2, noise=0.0)
    fitted = fit_deformation_basis(deltas, 5)
    assert np.isfinite(fitted.basis).all() and (np.linalg.norm(fitted.basis, axis=1) > 0).all()
    unit = fitted.basis / np.linalg.norm(fitted.basis, axis=1, keepdims=True)
    np.testing.assert_allclose(unit @ unit.T, np.eye(5), atol=1e-5)  # completed beyond rank 2, orthogonally
    coefficients = linear_basis.coefficients(torch.from_numpy(deltas).float(), torch.from_numpy(fitted.mean),
                                             torch.from_numpy(fitted.basis))
    assert torch.isfinite(coefficients).all()
    with pytest.raises(ValueError, match="components"):
        fit_deformation_basis(deltas, 51)
