"""The lessons: their manifests read and checked, gathered in the catalog, their listings and pages."""
