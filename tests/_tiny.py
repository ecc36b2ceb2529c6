"""The smallest config that runs the whole protocol in a few seconds (batch, provenance and
table tests), with the evolution steps, test runs and a tail (a sweep block) to vary."""


def tiny(steps=20, test_runs=2, stall=True, tail=""):
    """The tiny foraging config as YAML text."""
    return ("task: foraging\npreset: geese2019\nseed: 5\nrecord_every: 10\nworld: {size: [60, 60]}\n"
            f"evolution: {{steps: {steps}, agents: 12}}\ntest: {{steps: 20, runs: {test_runs}}}\n"
            + ("ge: {stall_steps: 5}\n" if stall else "") + tail)
