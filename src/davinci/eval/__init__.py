"""Trajectory accuracy: the Kümmerle et al. 2009 relation metric and absolute trajectory error."""

from davinci.eval.ate import AteScore, align_rigid_2d, ate_rmse, similarity_scale
from davinci.eval.relations import RelationScore, load_relations, relation_errors

__all__ = [
    "AteScore",
    "RelationScore",
    "align_rigid_2d",
    "ate_rmse",
    "load_relations",
    "relation_errors",
    "similarity_scale",
]
