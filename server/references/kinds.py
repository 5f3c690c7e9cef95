"""The kinds of ray-traced reference the job system (server/references/jobs.py) computes:
each one's scene file, fields (its route's query parameters, server/references/routes.py),
algorithm version and image."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from server.references import ambient_occlusion, area_light, ray_scene
from server.references.jobs import ReferenceRequest
from server.references.ray_scene import Progress


@dataclass(frozen=True)
class OcclusionRequest(ReferenceRequest):
    """SSAO's reference: the accessibility within `radius`, with `rays` rays a pixel."""

    kind = "ssao"
    scene_file = ambient_occlusion.SCENE_FILE
    version = ambient_occlusion.ALGORITHM_VERSION

    radius: float
    rays: int = ambient_occlusion.RAYS

    def image(self, scene: bytes, progress: Progress) -> np.ndarray:
        return ambient_occlusion.ray_traced_image(
            ray_scene.scene_from_json(scene), self.view, self.projection, self.width, self.height, self.radius,
            self.rays, progress=progress,
        )


@dataclass(frozen=True)
class AreaLightRequest(ReferenceRequest):
    """Shadow mapping's reference: the visibility of the square light of side lightSize
    centred on (lightX, lightY, lightZ), with `samples` shadow rays a pixel."""

    kind = "shadow-mapping"
    scene_file = area_light.SCENE_FILE
    version = area_light.ALGORITHM_VERSION

    # camelCase: named as the query parameters and the lesson's own.
    lightX: float
    lightY: float
    lightZ: float
    lightSize: float
    samples: int = area_light.SAMPLES

    def image(self, scene: bytes, progress: Progress) -> np.ndarray:
        values = area_light.visibility_image(
            area_light.scene_from_json(scene), self.view, self.projection, self.width, self.height,
            (self.lightX, self.lightY, self.lightZ), self.lightSize, self.samples, progress,
        )
        return ray_scene.grey_image(values.ravel(), ~np.isnan(values.ravel()), self.width, self.height)
