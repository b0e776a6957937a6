# Beyond the paper (issue 7, items 1-2): the shape operator from ∇̃N and the
# connection Laplacian ∇*∇: config["curvature"].


def curvature_targets():
    return []
