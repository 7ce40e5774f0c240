---
name: other
