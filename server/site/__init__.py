"""What every page shares, the lowest layer: paths, texts in both languages, templates, static files, the HTTP policy, the settings and the clocks."""
