"""genrob.sim"""
