// placeholder: filled in by the trajectory work
