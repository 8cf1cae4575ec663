"""genrob.scenes.procedural: procedural objects as data (cabinets, mix cabinets, doors, chairs; their
JSON round trip and named sets) and their MJCF builders."""
