"""genrob.robots"""
