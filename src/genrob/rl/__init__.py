"""genrob.rl"""
