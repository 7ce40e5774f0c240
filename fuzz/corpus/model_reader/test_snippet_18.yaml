simulation: {t_end: 1, solver: "proposed"}  # quoted, in a flow map
