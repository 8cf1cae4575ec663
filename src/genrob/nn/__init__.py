"""genrob.nn"""
