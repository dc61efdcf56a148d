camera:
  focal: 300
