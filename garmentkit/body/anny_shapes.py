"""anny's shape prior: adults of both genders from its age-conditioned phenotype distributions."""

import types

import numpy as np
import torch


class AnnyShapePrior:
    """Adult bodies of both genders: anny's age-conditioned Beta distributions (calibrated on WHO
    data), widened by a share of uniform draws so heights and weights cover their whole range."""

    def __init__(self, shape_names: list[str]) -> None:
        from anny.shape_distribution import SimpleShapeDistribution

        model = types.SimpleNamespace(dtype=torch.float64, device=torch.device("cpu"), phenotype_labels=shape_names)
        self._dist = SimpleShapeDistribution(model)
        self.names = list(shape_names)

    def _beta(self, rng: np.random.Generator, name: str, male: bool, age: float) -> float:
        group = "boys" if male else "girls"
        dist = getattr(self._dist, f"{group}_conditional_{name}_distribution")
        alpha, beta = (float(v) for v in dist.get_distribution_params(torch.tensor([age], dtype=torch.float64)))
        return float(rng.beta(alpha, beta))

    def sample(self, rng: np.random.Generator, cfg) -> np.ndarray:
        """(S,) float32 phenotypes in ``names`` order for the ``synth.shape`` section ``cfg``."""
        years = rng.uniform(*cfg.age_years)
        age = float(self._dist.morphological_age_mapping.morphological_to_anny_age(torch.tensor([years], dtype=torch.float64))[0])
        gender = rng.uniform(*cfg.gender)  # anny: 0 male, 1 female
        values = {"age": age, "gender": gender}
        wide = rng.uniform() < cfg.uniform_fraction
        for name in ("height", "weight", "muscle", "proportions"):
            values[name] = rng.uniform() if wide else self._beta(rng, name, gender <= 0.5, age)
        values["height"] = float(np.clip(values["height"], *cfg.height))
        values["weight"] = float(np.clip(values["weight"], *cfg.weight))
        return np.array([values[n] for n in self.names], dtype=np.float32)
