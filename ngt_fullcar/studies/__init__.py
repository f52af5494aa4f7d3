"""Studies that reproduce the thesis tables; ``scenarios/`` holds thin scripts that call them."""
