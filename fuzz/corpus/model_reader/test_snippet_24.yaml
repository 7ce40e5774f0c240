- {name: 'x'}
,
