"""Analytic oracle: what every pixel must be, computed in numpy from the lecture.

Shared modules, which every lesson's oracle uses:

- `rays`: rays through pixel centres with the demo's own camera matrices, exact hits
  against the course's shapes and the nearest hit, and shadow rays between points;
- `phong`: web/shaders/phong.frag in numpy, with a light visibility and an ambient
  accessibility;
- `pipeline`: the per-fragment pipeline (culling, stencil, depth test with polygon
  offset, depth mask, colour mask, the over operator) and the 8-bit framebuffer.

One module per lesson, which builds the lesson's draw sequence (or passes) from its
parameters in Python, independently of the JavaScript: `transparency`,
`projective_shadows`, `shadow_mapping`, `mirrors` and `ssao`.
"""
