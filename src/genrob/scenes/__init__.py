"""genrob.scenes"""
