simulation: {t_end: 1, solver: 'proposed'}
  ,
