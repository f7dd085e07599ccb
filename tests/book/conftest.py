import sys
from pathlib import Path

# make tests/book/book_contract.py importable as `book_contract`, and the
# book's own build helpers (book/_ext/make_pdf.py) as `make_pdf`
sys.path.insert(0, str(Path(__file__).parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "book" / "_ext"))
