"""genrob.embodiment"""
