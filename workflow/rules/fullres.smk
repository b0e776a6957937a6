# Beyond the paper (issue 7, item 3): full-resolution transport with expm_multiply:
# config["fullres"].


def fullres_targets():
    return []
