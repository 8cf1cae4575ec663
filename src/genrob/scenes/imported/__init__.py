"""genrob.scenes.imported: the import pipeline for real furniture (URDF / PartNet-Mobility): the furniture
rules on the URDF reader, convex decomposition, the imported objects' MJCF and visuals, the catalogues."""
