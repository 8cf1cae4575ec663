"""genrob.experiments"""
