# SPDX-License-Identifier: BSD-3-Clause
import sys

from .apps.cli import main

sys.exit(main())
