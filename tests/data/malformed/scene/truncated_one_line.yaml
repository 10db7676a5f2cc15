materials:
