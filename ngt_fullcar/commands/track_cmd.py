"""``ngt-fullcar track``: synthesize track irregularities, print or write the design layout."""

from __future__ import annotations

import argparse
import io
import math
from pathlib import Path

import numpy as np

from ..errors import ParameterError, UserError
from ..io import atomic_write_text, check_output_file
from ..parameters import LAYOUT_NAMES, PSD_NAMES, TrackParams
from ..paramtools import check_positive
from ..render.track import track_figure
from ..track import SYNTHESIS_LENGTH, band_variance, layout as get_layout, rail_irregularities

_DEFAULTS = TrackParams()

HELP = """\
Synthesize random track irregularities from an ERRI B176 spectrum (random-phase
inverse FFT over the band [lambda-min, lambda-max]) and/or print the design layout.

The profile is exactly the one a simulation with the same --seed, band and spacing
sees (the period of the synthesis is fixed at 13000 m, the Test Track 3 length, or
--length-m if longer). Columns of --out (CSV, SI units):
  x_m, z_m                           vertical irregularity z_v [m]
  x_m, z_left_m, z_right_m           with --rails: z_v + b phi, z_v - b phi [m],
                                     phi the crosslevel angle [rad], b = 0.75 m
  + z_design_m, cant_m, curvature_1_m, vertical_curvature_1_m
                                     with --layout: design height of the centre line,
                                     cant z_left - z_right, plan curvature (> 0 left),
                                     d2z/ds2. Rail height in a run = z_design -+ cant/2
                                     + the irregularity column.
With --layout and no --out the section table of the layout is printed.

examples:
  ngt-fullcar track --layout test-track-3
  ngt-fullcar track --psd vertical-high --length-m 20000 --seed 1 --out profile.csv
  ngt-fullcar track --rails --layout test-track-3 --out rails.csv --plot rails.png
"""


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "track", help="synthesize track irregularities (ERRI B176) and show the Test Track 3 layout",
        description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--psd", default=_DEFAULTS.psd_vertical, metavar="NAME",
                   help=f"vertical spectrum, one of {', '.join(PSD_NAMES)} "
                        f"(default {_DEFAULTS.psd_vertical}; ERRI 'high' = the study's track)")
    p.add_argument("--psd-crosslevel", default=_DEFAULTS.psd_crosslevel, metavar="NAME",
                   help=f"crosslevel spectrum for --rails (default {_DEFAULTS.psd_crosslevel})")
    p.add_argument("--length-m", type=float, default=2000.0,
                   help="length of track written, from s = 0 [m] (default 2000)")
    p.add_argument("--dx-m", type=float, default=_DEFAULTS.dx,
                   help=f"grid spacing [m] (default {_DEFAULTS.dx}; must be <= lambda-min/4)")
    p.add_argument("--lambda-min-m", type=float, default=_DEFAULTS.lambda_min,
                   help=f"shortest wavelength synthesized [m] (default {_DEFAULTS.lambda_min:g}: "
                        "short end of the ERRI B176 measured range)")
    p.add_argument("--lambda-max-m", type=float, default=_DEFAULTS.lambda_max,
                   help=f"longest wavelength synthesized [m] (default {_DEFAULTS.lambda_max:g}: "
                        "0.8 Hz at 440 km/h, below car-body bounce/pitch; EN 14363 D2)")
    p.add_argument("--seed", type=int, default=1,
                   help="random seed (integer >= 0; default 1); same seed, same track")
    p.add_argument("--rails", action="store_true",
                   help="write left and right rails (vertical + crosslevel) instead of z_m")
    p.add_argument("--layout", choices=LAYOUT_NAMES, default=None,
                   help="add the design geometry columns; without --out print its section table")
    p.add_argument("--out", type=Path, default=None, metavar="FILE.csv",
                   help="CSV file to write (atomically)")
    p.add_argument("--plot", type=Path, default=None, metavar="FILE.png",
                   help="draw the profile and its Welch PSD over the target PSD")
    p.set_defaults(func=run)


#: the longest profile the command writes [m]; [A] 1000 km: 1e7 points at dx = 0.1 m,
#: about 0.5 GB of arrays while it is synthesized
MAX_LENGTH_M = 1e6
#: the most points of a profile the command writes (1000 km at 0.1 m)
MAX_POINTS = 1e7


def _profiles(args, track: TrackParams):
    check_positive("--length-m", args.length_m)
    if args.length_m > MAX_LENGTH_M:
        raise UserError(f"--length-m = {args.length_m:g} is not allowed: must be <= "
                        f"{MAX_LENGTH_M:g} m")
    if args.length_m / track.dx > MAX_POINTS:
        raise UserError(f"--length-m / --dx-m = {args.length_m / track.dx:.3g} points is not "
                        f"allowed: must be <= {MAX_POINTS:.0e}")
    n = int(math.floor(args.length_m / track.dx + 1e-9)) + 1
    period = max(SYNTHESIS_LENGTH, n * track.dx)
    irr = rail_irregularities(track, args.seed, period)
    x = np.arange(n) * track.dx
    return x, irr, n


#: TrackParams field -> the option that sets it, to name the option in error messages
_FLAGS = {"psd_vertical": "--psd", "psd_crosslevel": "--psd-crosslevel",
          "lambda_min": "--lambda-min-m", "lambda_max": "--lambda-max-m", "dx": "--dx-m"}


def run(args) -> int:
    try:
        track = TrackParams(psd_vertical=args.psd, psd_crosslevel=args.psd_crosslevel,
                            lambda_min=args.lambda_min_m, lambda_max=args.lambda_max_m,
                            dx=args.dx_m, layout=args.layout or "straight")
    except ParameterError as exc:
        msg = str(exc)
        field = msg.split(" ", 1)[0]
        if field in _FLAGS:
            msg = f"{_FLAGS[field]} ({msg}"
            msg = msg.replace(" = ", ") = ", 1)
        raise UserError(msg) from None
    if args.seed < 0:
        raise UserError(f"--seed = {args.seed} is not allowed: must be an integer >= 0")
    # the outputs are checked before anything is synthesized
    if args.out is not None:
        check_output_file(args.out, "--out")
    if args.plot is not None:
        check_output_file(args.plot, "--plot")
    lay = get_layout(args.layout) if args.layout else None
    if lay is not None and args.out is None and args.plot is None:
        print(lay.format_table())
        return 0

    x, irr, n = _profiles(args, track)
    cols = {"x_m": x}
    if args.rails:
        cols["z_left_m"] = irr.left[:n]
        cols["z_right_m"] = irr.right[:n]
    else:
        cols["z_m"] = irr.vertical[:n]
    if lay is not None:
        cols["z_design_m"] = lay.height(x)
        cols["cant_m"] = lay.cant(x)
        cols["curvature_1_m"] = lay.curvature(x)
        cols["vertical_curvature_1_m"] = lay.vertical_curvature(x)

    target = math.sqrt(band_variance(track.psd_vertical, track.lambda_min, track.lambda_max))
    print(f"vertical irregularity {track.psd_vertical}, {track.lambda_min:g}-{track.lambda_max:g} m, "
          f"dx {track.dx:g} m, seed {args.seed}: {n} points over {x[-1]:g} m, "
          f"std {np.std(irr.vertical[:n]) * 1e3:.3f} mm (target over the band "
          f"{target * 1e3:.3f} mm)")
    if args.out is not None:
        buf = io.StringIO()
        np.savetxt(buf, np.column_stack(list(cols.values())), delimiter=",",
                   fmt=["%.4f"] + ["%.9e"] * (len(cols) - 1), header=",".join(cols), comments="")
        atomic_write_text(args.out, buf.getvalue())
        print(f"wrote {args.out} ({', '.join(cols)})")
    if args.plot is not None:
        track_figure(args.plot, x, irr, n, track, args.rails, lay)
        print(f"wrote {args.plot}")
    return 0
