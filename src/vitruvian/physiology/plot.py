def plot_heart_rate(*a, **k): pass
