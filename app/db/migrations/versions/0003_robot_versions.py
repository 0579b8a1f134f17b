"""robot versions (a lineage of uploads under one name, numbered 1, 2, ...) and free-text labels
of robots and experiments

Robots that existed before are version 1 of a lineage of their own.

Revision ID: 0003
Revises: 0002
"""

from alembic import op
import sqlalchemy as sa


revision = '0003'
down_revision = '0002'
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table('robots', schema=None) as batch_op:
        batch_op.add_column(sa.Column('lineage_id', sa.Integer(), nullable=True))
        batch_op.add_column(sa.Column('version', sa.Integer(), nullable=False, server_default='1'))
        batch_op.add_column(sa.Column('label', sa.String(length=200), nullable=True))
        batch_op.create_index(batch_op.f('ix_robots_lineage_id'), ['lineage_id'], unique=False)
    robots = sa.table('robots', sa.column('id', sa.Integer()), sa.column('lineage_id', sa.Integer()))
    op.execute(robots.update().values(lineage_id=robots.c.id))
    with op.batch_alter_table('robots', schema=None) as batch_op:
        batch_op.alter_column('version', server_default=None)
    with op.batch_alter_table('experiments', schema=None) as batch_op:
        batch_op.add_column(sa.Column('label', sa.String(length=200), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table('experiments', schema=None) as batch_op:
        batch_op.drop_column('label')
    with op.batch_alter_table('robots', schema=None) as batch_op:
        batch_op.drop_index(batch_op.f('ix_robots_lineage_id'))
        batch_op.drop_column('label')
        batch_op.drop_column('version')
        batch_op.drop_column('lineage_id')
